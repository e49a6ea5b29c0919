#pragma once
// The distinct transmitter frequencies of a survey: the peaks of the
// spectrum of every frequency the decoder measured (the calibration paper's
// Fig. 7), made sharper than a fixed-bin histogram by giving each
// measurement its own width: a kernel density with each detection's
// frequency sigma, floored by a fraction of one sensor row of period (the
// resolution of the stripe pattern itself, f^2 * line_time per row).
//
// Two maxima are two transmitters only if they are at least
// separation_sigmas kernel widths apart and the density between them dips
// below valley_ratio of the lower one; a peak needs min_peak_detections
// detections. Pure functions.

#include <cstddef>
#include <span>
#include <vector>

#include "core/expected.h"

namespace vlp::calibration {

inline constexpr std::size_t kMaxFrequencySamples = 10'000'000;
// The density grid; a finer step than this many bins would need is coarsened.
inline constexpr std::size_t kMaxSpectrumBins = 1u << 21;

struct FrequencySample {
  double frequency_hz = 0.0;
  double sigma_hz = 0.0;  // the decoder's 1-sigma
  double weight = 1.0;    // e.g. the decoder's confidence, > 0
};

struct PeakFinderConfig {
  double line_time_s = 0.0;  // required: the row-derived floor depends on it
  // Kernel floors: no measurement is trusted to better than this fraction of
  // one row of stripe period, nor than min_sigma_hz.
  double min_sigma_rows = 0.02;
  double min_sigma_hz = 0.5;
  double separation_sigmas = 4.0;
  double valley_ratio = 0.5;
  std::size_t min_peak_detections = 5;
  // A detection belongs to a peak when within gate_sigmas of it (its own and
  // the peak's kernel width combined); else it is a frequency outlier.
  double gate_sigmas = 4.0;
};

Status validate(const PeakFinderConfig& config);

struct FrequencyPeak {
  double frequency_hz = 0.0;     // the density's maximum (refined later from the members)
  double kernel_sigma_hz = 0.0;  // typical kernel width of the detections there
  double height = 0.0;           // density at the maximum
  std::size_t support = 0;       // detections assigned to it
};

// Peaks sorted by increasing frequency. Errors: a bad config, too many
// samples, a non-finite or non-positive frequency, sigma or weight (naming
// the sample). No samples give no peaks.
Expected<std::vector<FrequencyPeak>> find_frequency_peaks(std::span<const FrequencySample> samples,
                                                          const PeakFinderConfig& config);

// Per sample, the index of the peak it belongs to (nearest in combined
// sigmas, within gate_sigmas), or -1.
std::vector<int> assign_to_peaks(std::span<const FrequencySample> samples, std::span<const FrequencyPeak> peaks,
                                 const PeakFinderConfig& config);

// The kernel width find_frequency_peaks gives a sample.
double kernel_sigma_hz(const FrequencySample& sample, const PeakFinderConfig& config);

}  // namespace vlp::calibration
