#include "calibration/frequency_peaks.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace vlp::calibration {
namespace {

constexpr double kLineTimeS = 29e-6;

PeakFinderConfig config() {
  PeakFinderConfig c;
  c.line_time_s = kLineTimeS;
  return c;
}

void add(std::vector<FrequencySample>& out, double f_hz, double sigma_hz, int count, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, sigma_hz);
  for (int i = 0; i < count; ++i) out.push_back({f_hz + noise(rng), sigma_hz, 1.0});
}

TEST(FrequencyPeaks, FindsEachTransmitterOfAPlan) {
  std::mt19937 rng(1);
  std::vector<FrequencySample> s;
  const std::vector<double> truth = {1565.4, 2025.8, 2869.9, 4919.8};  // the paper's Table 1
  for (double f : truth) add(s, f, 0.002 * f, 60, rng);
  auto peaks = find_frequency_peaks(s, config());
  ASSERT_TRUE(peaks.ok()) << peaks.error().message;
  ASSERT_EQ(peaks->size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR((*peaks)[i].frequency_hz, truth[i], 0.002 * truth[i]) << i;
    EXPECT_EQ((*peaks)[i].support, 60u) << i;
  }
}

TEST(FrequencyPeaks, SeparatesCloseFrequenciesButNotOneBroadPeak) {
  std::mt19937 rng(2);
  std::vector<FrequencySample> two;
  add(two, 1500.0, 2.0, 80, rng);  // 40 Hz apart: the map's minimum same-view gap
  add(two, 1540.0, 2.0, 80, rng);
  auto peaks = find_frequency_peaks(two, config());
  ASSERT_TRUE(peaks.ok());
  ASSERT_EQ(peaks->size(), 2u);
  EXPECT_NEAR((*peaks)[0].frequency_hz, 1500.0, 1.5);
  EXPECT_NEAR((*peaks)[1].frequency_hz, 1540.0, 1.5);

  // 4 Hz apart with 2 Hz sigmas is one transmitter as far as anyone can tell.
  std::vector<FrequencySample> one;
  add(one, 1500.0, 2.0, 80, rng);
  add(one, 1504.0, 2.0, 80, rng);
  peaks = find_frequency_peaks(one, config());
  ASSERT_TRUE(peaks.ok());
  EXPECT_EQ(peaks->size(), 1u);
}

TEST(FrequencyPeaks, ReusedFrequencyIsOnePeakWithAllItsDetections) {
  std::mt19937 rng(3);
  std::vector<FrequencySample> s;
  add(s, 2500.0, 3.0, 50, rng);  // LED A
  add(s, 2500.0, 3.0, 40, rng);  // LED B, far away, same frequency
  auto peaks = find_frequency_peaks(s, config());
  ASSERT_TRUE(peaks.ok());
  ASSERT_EQ(peaks->size(), 1u);
  EXPECT_EQ((*peaks)[0].support, 90u);
}

TEST(FrequencyPeaks, DropsThinPeaksAndGatesOutliers) {
  std::mt19937 rng(4);
  std::vector<FrequencySample> s;
  add(s, 3000.0, 4.0, 50, rng);
  add(s, 4100.0, 4.0, 3, rng);  // fewer than min_peak_detections
  s.push_back({3500.0, 4.0, 1.0});
  auto peaks = find_frequency_peaks(s, config());
  ASSERT_TRUE(peaks.ok());
  ASSERT_EQ(peaks->size(), 1u);
  const auto members = assign_to_peaks(s, *peaks, config());
  EXPECT_EQ(members[0], 0);
  EXPECT_EQ(members.back(), -1);  // 3500 Hz is near no transmitter
  EXPECT_EQ(members[50], -1);
}

TEST(FrequencyPeaks, KernelIsNeverNarrowerThanAFractionOfARow) {
  const PeakFinderConfig c = config();
  const FrequencySample s{5000.0, 0.0, 1.0};
  // One row of period at 5 kHz and 29 us is 725 Hz.
  EXPECT_NEAR(kernel_sigma_hz(s, c), c.min_sigma_rows * 5000.0 * 5000.0 * kLineTimeS, 1e-9);
}

TEST(FrequencyPeaks, RefusesBadInput) {
  std::vector<FrequencySample> s = {{1000.0, 1.0, 1.0}, {-5.0, 1.0, 1.0}};
  auto peaks = find_frequency_peaks(s, config());
  ASSERT_FALSE(peaks.ok());
  EXPECT_NE(peaks.error().message.find("sample 1"), std::string::npos);
  PeakFinderConfig bad = config();
  bad.line_time_s = 0.0;
  EXPECT_FALSE(find_frequency_peaks({}, bad).ok());
  auto none = find_frequency_peaks({}, config());
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace vlp::calibration
