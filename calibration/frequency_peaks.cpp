#include "calibration/frequency_peaks.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace vlp::calibration {
namespace {

constexpr double kKernelReachSigmas = 5.0;  // the Gaussian is cut off beyond this
constexpr double kBinsPerSigma = 4.0;

std::string str(double v) { return std::to_string(v); }

}  // namespace

Status validate(const PeakFinderConfig& c) {
  if (!(c.line_time_s > 0.0) || !std::isfinite(c.line_time_s))
    return make_error(ErrorCode::kInvalidArgument, "peak finder line_time_s " + str(c.line_time_s) + " must be positive");
  if (!(c.min_sigma_rows >= 0.0) || !(c.min_sigma_hz > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "peak finder kernel floors (" + str(c.min_sigma_rows) + " rows, " +
                                                       str(c.min_sigma_hz) + " Hz) must be >= 0 and > 0");
  if (!(c.separation_sigmas > 0.0) || !(c.gate_sigmas > 0.0))
    return make_error(ErrorCode::kInvalidArgument, "peak finder separation_sigmas " + str(c.separation_sigmas) +
                                                       " and gate_sigmas " + str(c.gate_sigmas) + " must be positive");
  if (!(c.valley_ratio > 0.0 && c.valley_ratio <= 1.0))
    return make_error(ErrorCode::kInvalidArgument, "peak finder valley_ratio " + str(c.valley_ratio) + " outside (0, 1]");
  if (c.min_peak_detections < 1)
    return make_error(ErrorCode::kInvalidArgument, "peak finder min_peak_detections must be at least 1");
  return Status::Ok();
}

double kernel_sigma_hz(const FrequencySample& s, const PeakFinderConfig& c) {
  // One row of period at frequency f is f^2 * line_time in frequency.
  const double row_hz = s.frequency_hz * s.frequency_hz * c.line_time_s;
  return std::max({s.sigma_hz, c.min_sigma_hz, c.min_sigma_rows * row_hz});
}

Expected<std::vector<FrequencyPeak>> find_frequency_peaks(std::span<const FrequencySample> samples,
                                                          const PeakFinderConfig& config) {
  if (Status s = validate(config); !s) return s.error();
  if (samples.size() > kMaxFrequencySamples) {
    return make_error(ErrorCode::kLimitExceeded, std::to_string(samples.size()) + " frequency samples, more than " +
                                                     std::to_string(kMaxFrequencySamples));
  }
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const FrequencySample& s = samples[i];
    if (!std::isfinite(s.frequency_hz) || !(s.frequency_hz > 0.0) || !std::isfinite(s.sigma_hz) ||
        s.sigma_hz < 0.0 || !std::isfinite(s.weight) || !(s.weight > 0.0)) {
      return make_error(ErrorCode::kInvalidArgument, "frequency sample " + std::to_string(i) + " (" +
                                                         str(s.frequency_hz) + " Hz, sigma " + str(s.sigma_hz) +
                                                         ", weight " + str(s.weight) + ") is not usable");
    }
  }
  std::vector<FrequencyPeak> peaks;
  if (samples.empty()) return peaks;

  std::vector<double> sigmas(samples.size());
  double lo = samples[0].frequency_hz, hi = lo, finest = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    sigmas[i] = kernel_sigma_hz(samples[i], config);
    lo = std::min(lo, samples[i].frequency_hz - kKernelReachSigmas * sigmas[i]);
    hi = std::max(hi, samples[i].frequency_hz + kKernelReachSigmas * sigmas[i]);
    finest = i == 0 ? sigmas[i] : std::min(finest, sigmas[i]);
  }
  double step = finest / kBinsPerSigma;
  const std::size_t bins_wanted = static_cast<std::size_t>(std::ceil((hi - lo) / step)) + 1;
  if (bins_wanted > kMaxSpectrumBins) step = (hi - lo) / static_cast<double>(kMaxSpectrumBins - 1);
  const std::size_t bins = std::min(bins_wanted, kMaxSpectrumBins);

  // Density and, alongside it, the density-weighted kernel width: the local
  // resolution at each frequency, which sets how far apart peaks must be.
  std::vector<double> density(bins, 0.0), width(bins, 0.0);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double f = samples[i].frequency_hz, s = sigmas[i];
    const double norm = samples[i].weight / s;
    const auto first = static_cast<std::size_t>(std::max(0.0, std::floor((f - kKernelReachSigmas * s - lo) / step)));
    const auto last = std::min(bins - 1, static_cast<std::size_t>(std::ceil((f + kKernelReachSigmas * s - lo) / step)));
    for (std::size_t b = first; b <= last; ++b) {
      const double z = (lo + static_cast<double>(b) * step - f) / s;
      const double k = norm * std::exp(-0.5 * z * z);
      density[b] += k;
      width[b] += k * s;
    }
  }

  struct Candidate {
    std::size_t bin;
    double height;
  };
  std::vector<Candidate> maxima;
  for (std::size_t b = 0; b < bins; ++b) {
    const double left = b > 0 ? density[b - 1] : 0.0;
    const double right = b + 1 < bins ? density[b + 1] : 0.0;
    if (density[b] > left && density[b] >= right && density[b] > 0.0) maxima.push_back({b, density[b]});
  }
  std::sort(maxima.begin(), maxima.end(), [](const Candidate& a, const Candidate& b) {
    return a.height != b.height ? a.height > b.height : a.bin < b.bin;
  });

  std::vector<std::size_t> accepted_bins;
  for (const Candidate& c : maxima) {
    const double sigma_c = width[c.bin] / density[c.bin];
    bool distinct = true;
    for (std::size_t a : accepted_bins) {
      const double sigma_a = width[a] / density[a];
      const double gap = std::abs(static_cast<double>(a) - static_cast<double>(c.bin)) * step;
      if (gap < config.separation_sigmas * std::hypot(sigma_a, sigma_c)) {
        distinct = false;
        break;
      }
      const auto [from, to] = std::minmax(a, c.bin);
      const double valley = *std::min_element(density.begin() + static_cast<std::ptrdiff_t>(from),
                                              density.begin() + static_cast<std::ptrdiff_t>(to) + 1);
      if (valley > config.valley_ratio * c.height) {
        distinct = false;
        break;
      }
    }
    if (!distinct) continue;
    accepted_bins.push_back(c.bin);
    peaks.push_back(FrequencyPeak{lo + static_cast<double>(c.bin) * step, sigma_c, c.height, 0});
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const FrequencyPeak& a, const FrequencyPeak& b) { return a.frequency_hz < b.frequency_hz; });

  // Support; peaks with too few detections go, and their detections are
  // offered to the remaining ones, which can only gain (repeat until stable).
  for (;;) {
    for (auto& p : peaks) p.support = 0;
    for (int index : assign_to_peaks(samples, peaks, config))
      if (index >= 0) ++peaks[static_cast<std::size_t>(index)].support;
    const auto weak = [&](const FrequencyPeak& p) { return p.support < config.min_peak_detections; };
    if (std::none_of(peaks.begin(), peaks.end(), weak)) break;
    std::erase_if(peaks, weak);
  }
  return peaks;
}

std::vector<int> assign_to_peaks(std::span<const FrequencySample> samples, std::span<const FrequencyPeak> peaks,
                                 const PeakFinderConfig& config) {
  std::vector<int> out(samples.size(), -1);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double s = kernel_sigma_hz(samples[i], config);
    double best = config.gate_sigmas;
    for (std::size_t p = 0; p < peaks.size(); ++p) {
      const double z = std::abs(samples[i].frequency_hz - peaks[p].frequency_hz) /
                       std::hypot(s, peaks[p].kernel_sigma_hz);
      if (z <= best) {
        best = z;
        out[i] = static_cast<int>(p);
      }
    }
  }
  return out;
}

}  // namespace vlp::calibration
