#include "sim/on_fraction.h"

#include <algorithm>
#include <cmath>

namespace vlp::sim {
namespace {

// Whole periods and the fraction of the current one since the wave's phase,
// kept apart so that long recordings (10^6 periods) lose no precision when
// two instants are subtracted.
struct CycleCount {
  double whole = 0.0;
  double fraction = 0.0;  // [0, 1)
};

CycleCount cycles_at(const SquareWave& wave, double t_s) {
  const double cycles = (t_s - wave.phase_s) * wave.frequency_hz;
  const double whole = std::floor(cycles);
  return {whole, std::clamp(cycles - whole, 0.0, 1.0)};
}

}  // namespace

double on_time_s(const SquareWave& wave, double start_s, double end_s) {
  if (!(end_s > start_s) || !(wave.frequency_hz > 0.0)) return 0.0;
  const CycleCount a = cycles_at(wave, start_s);
  const CycleCount b = cycles_at(wave, end_s);
  // Each whole period contributes half a period of light; within a period
  // the light is on for its first half.
  const double on_cycles = (b.whole - a.whole) * 0.5 + std::min(b.fraction, 0.5) - std::min(a.fraction, 0.5);
  return std::max(0.0, on_cycles / wave.frequency_hz);
}

double on_fraction(const SquareWave& wave, double start_s, double window_s) {
  if (!(window_s > 0.0)) return cycles_at(wave, start_s).fraction < 0.5 ? 1.0 : 0.0;
  return std::clamp(on_time_s(wave, start_s, start_s + window_s) / window_s, 0.0, 1.0);
}

}  // namespace vlp::sim
