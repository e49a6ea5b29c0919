#include "tools/loadgen/late_answers.h"

#include <algorithm>
#include <utility>

namespace vlp::loadgen {

LateAnswers find_late_answers(std::span<const std::uint32_t> latencies_us, std::span<const std::uint32_t> sent_ms,
                              std::uint32_t late_us, std::uint32_t window_ms) {
  window_ms = std::max<std::uint32_t>(window_ms, 1);
  LateAnswers out;
  out.samples = std::min(latencies_us.size(), sent_ms.size());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> late;  // (window index, latency)
  for (std::size_t i = 0; i < out.samples; ++i) {
    if (latencies_us[i] > late_us) late.emplace_back(sent_ms[i] / window_ms, latencies_us[i]);
  }
  out.late = late.size();
  std::sort(late.begin(), late.end());
  std::uint32_t last_window = 0;
  for (const auto& [window, latency_us] : late) {
    if (out.bursts.empty() || window > last_window + 1) out.bursts.push_back(LateBurst{window * window_ms, 0, 0, 0});
    LateBurst& burst = out.bursts.back();
    last_window = window;
    burst.end_ms = (window + 1) * window_ms;
    ++burst.answers;
    burst.worst_us = std::max(burst.worst_us, latency_us);
  }
  return out;
}

std::vector<LateBurst> largest_bursts(const std::vector<LateBurst>& bursts, std::size_t count) {
  std::vector<LateBurst> shown = bursts;
  std::stable_sort(shown.begin(), shown.end(),
                   [](const LateBurst& a, const LateBurst& b) { return a.answers > b.answers; });
  if (shown.size() > count) shown.resize(count);
  std::sort(shown.begin(), shown.end(),
            [](const LateBurst& a, const LateBurst& b) { return a.first_window_ms < b.first_window_ms; });
  return shown;
}

}  // namespace vlp::loadgen
