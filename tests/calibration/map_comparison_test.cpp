#include "calibration/map_comparison.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "calibration/rigid_alignment.h"

namespace vlp::calibration {
namespace {

LedMap reference() {
  LedMap m;
  m.building = "ref";
  const double f[] = {1500.0, 1800.0, 2300.0, 3100.0, 4700.0, 1500.0};  // 1 and 6 share a frequency
  const double xy[][2] = {{1.5, 1.5}, {3.6, 1.4}, {5.7, 1.5}, {1.6, 3.4}, {3.5, 3.5}, {9.5, 3.4}};
  for (std::uint32_t i = 0; i < 6; ++i) {
    Led l;
    l.id = i + 1;
    l.frequency_hz = f[i];
    l.position_m = Eigen::Vector3d(xy[i][0], xy[i][1], 2.73 + 0.02 * (i % 3));
    l.diameter_m = 0.15;
    m.leds.push_back(l);
  }
  return m;
}

// The reference seen from another frame: rotated about z and shifted, with
// other ids in another order and frequencies a little off.
LedMap moved(const LedMap& ref, double yaw_rad, const Eigen::Vector3d& shift) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  LedMap m;
  for (auto it = ref.leds.rbegin(); it != ref.leds.rend(); ++it) {
    Led l = *it;
    l.id = 100 + it->id;
    l.frequency_hz += 1.5;
    l.position_m = r * it->position_m + shift;
    m.leds.push_back(l);
  }
  return m;
}

TEST(RigidAlignment, RecoversAKnownTransform) {
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -0.4, 1.0).normalized())).toRotationMatrix();
  const Eigen::Vector3d t(1.0, -2.0, 0.5);
  std::vector<Eigen::Vector3d> a = {{0, 0, 0}, {1, 0, 0.1}, {0, 2, 0.3}, {3, 1, -0.2}}, b;
  for (const auto& p : a) b.push_back(r * p + t);
  auto fit = fit_rigid_transform(a, b, AlignmentKind::kSpatial);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_LT((fit->rotation - r).norm(), 1e-9);
  EXPECT_LT((fit->translation_m - t).norm(), 1e-9);

  const Eigen::Matrix3d rz = Eigen::AngleAxisd(-2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.clear();
  for (const auto& p : a) b.push_back(rz * p + t);
  auto planar = fit_rigid_transform(a, b, AlignmentKind::kPlanar);
  ASSERT_TRUE(planar.ok());
  EXPECT_LT((planar->rotation - rz).norm(), 1e-9);
  EXPECT_LT((planar->translation_m - t).norm(), 1e-9);
}

TEST(RigidAlignment, RefusesDegenerateSets) {
  std::vector<Eigen::Vector3d> one = {{1, 1, 1}};
  EXPECT_FALSE(fit_rigid_transform(one, one, AlignmentKind::kPlanar).ok());
  std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_FALSE(fit_rigid_transform(line, line, AlignmentKind::kSpatial).ok());
  std::vector<Eigen::Vector3d> spot = {{1, 1, 0}, {1, 1, 0}};
  EXPECT_FALSE(fit_rigid_transform(spot, spot, AlignmentKind::kPlanar).ok());
}

TEST(MapComparison, KnownRigidTransformGivesZeroError) {
  const LedMap ref = reference();
  const LedMap survey = moved(ref, 0.7, Eigen::Vector3d(-3.0, 12.0, 0.0));
  auto c = compare_maps(survey, ref);
  ASSERT_TRUE(c.ok()) << c.error().message;
  ASSERT_EQ(c->matches.size(), 6u);
  EXPECT_TRUE(c->aligned);
  for (const LedMatch& m : c->matches) {
    EXPECT_EQ(m.survey_id, 100 + m.reference_id);  // the reused frequency matched by place
    EXPECT_NEAR(m.frequency_error_hz, 1.5, 1e-9);
  }
  EXPECT_LT(c->position_error_m.max_abs, 1e-9);
  EXPECT_LT(c->vertical_error_m.max_abs, 1e-9);
  EXPECT_EQ(c->distances.size(), 15u);
  EXPECT_LT(c->distance_error_m.max_abs, 1e-9);
  EXPECT_NEAR(c->frequency_error_hz.mean_abs, 1.5, 1e-9);
  EXPECT_TRUE(c->unmatched_survey_ids.empty());
  EXPECT_TRUE(c->unmatched_reference_ids.empty());
}

TEST(MapComparison, OneDisplacedLedShowsInItsDistances) {
  const LedMap ref = reference();
  LedMap survey = moved(ref, -0.2, Eigen::Vector3d(0.5, 0.5, 0.0));
  // Survey LED 103 is reference 3: move it 4 cm along x in the survey frame.
  for (Led& l : survey.leds)
    if (l.id == 103) l.position_m.x() += 0.04;
  auto c = compare_maps(survey, ref);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c->matches.size(), 6u);
  EXPECT_GT(c->distance_error_m.max_abs, 0.02);
  EXPECT_LE(c->distance_error_m.max_abs, 0.04 + 1e-9);
  for (const DistanceError& d : c->distances) {
    if (d.reference_a != 3 && d.reference_b != 3) {
      EXPECT_LT(std::abs(d.error_m), 1e-9);
    }
  }
  // The least-squares alignment spreads the 4 cm over all LEDs, most on LED 3.
  const auto worst = std::max_element(c->matches.begin(), c->matches.end(), [](const auto& a, const auto& b) {
    return a.horizontal_error_m < b.horizontal_error_m;
  });
  EXPECT_EQ(worst->reference_id, 3u);
}

TEST(MapComparison, CountsMissedAndInventedLeds) {
  const LedMap ref = reference();
  LedMap survey = moved(ref, 0.0, Eigen::Vector3d::Zero());
  survey.leds.erase(survey.leds.begin());  // reference 6 (the reversed first) is missed
  Led invented;
  invented.id = 999;
  invented.frequency_hz = 4000.0;
  invented.position_m = Eigen::Vector3d(0, 0, 2.7);
  invented.diameter_m = 0.15;
  survey.leds.push_back(invented);
  auto c = compare_maps(survey, ref);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->matches.size(), 5u);
  ASSERT_EQ(c->unmatched_reference_ids.size(), 1u);
  EXPECT_EQ(c->unmatched_reference_ids[0], 6u);
  ASSERT_EQ(c->unmatched_survey_ids.size(), 1u);
  EXPECT_EQ(c->unmatched_survey_ids[0], 999u);
}

TEST(MapComparison, RefusesEmptyMaps) {
  auto c = compare_maps(LedMap{}, reference());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("surveyed"), std::string::npos);
}

}  // namespace
}  // namespace vlp::calibration
