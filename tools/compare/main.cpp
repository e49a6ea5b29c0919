// vlp-compare: are two runs' answers to one recording the same? Compares two
// positions.csv files row by row (evaluation/answer_comparison.h) and exits
// 0 when they agree within the tolerance, 1 when they differ, 2 on bad input.
// scripts/determinism.sh uses it to hold `vlp-admin replay` against
// `vlp-replay`.

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "evaluation/answer_comparison.h"
#include "recording/recording_csv.h"

namespace {
constexpr double kMaxToleranceMm = 1e6;
constexpr double kMaxToleranceDeg = 360.0;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compare two positions.csv files: same source and LEDs, poses within a tolerance"};
  std::string first, second;
  double max_position_mm = 1.0, max_yaw_deg = 0.01;
  app.add_option("FIRST", first, "positions.csv (e.g. vlp-replay's)")->required();
  app.add_option("SECOND", second, "positions.csv (e.g. vlp-admin replay's)")->required();
  app.add_option("--max-position-mm", max_position_mm, "largest allowed position difference")
      ->check(CLI::Range(0.0, kMaxToleranceMm))
      ->capture_default_str();
  app.add_option("--max-yaw-deg", max_yaw_deg, "largest allowed yaw difference")
      ->check(CLI::Range(0.0, kMaxToleranceDeg))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  auto a = vlp::read_positions_csv(first);
  if (!a) {
    std::fprintf(stderr, "vlp-compare: %s\n", a.error().message.c_str());
    return 2;
  }
  auto b = vlp::read_positions_csv(second);
  if (!b) {
    std::fprintf(stderr, "vlp-compare: %s\n", b.error().message.c_str());
    return 2;
  }
  vlp::evaluation::ComparisonTolerance tolerance;
  tolerance.max_position_m = max_position_mm * 1e-3;
  tolerance.max_yaw_rad = max_yaw_deg * 3.14159265358979323846 / 180.0;
  const vlp::evaluation::AnswerComparison c = vlp::evaluation::compare_answers(*a, *b, tolerance);
  std::printf("%s\n", vlp::evaluation::format_comparison(c).c_str());
  return c.same() ? 0 : 1;
}
