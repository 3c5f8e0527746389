#include "planegrip/mapping/plane_registration.hpp"

#include <gtest/gtest.h>

namespace planegrip::mapping {
namespace {

constexpr double kDeg = M_PI / 180.0;

// An upright rectangle through `centre` with outward normal at `heading` (rad), 0.2 wide.
perception::WorldPlane Upright(const Eigen::Vector2d& centre, double heading) {
  perception::WorldPlane p;
  p.plane.normal = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  p.centroid_W = Eigen::Vector3d(centre.x(), centre.y(), 0.075);
  p.plane.offset_m = -p.plane.normal.dot(p.centroid_W);
  const Eigen::Vector3d along(-std::sin(heading), std::cos(heading), 0.0);
  for (double s : {-0.1, 0.1}) {
    for (double z : {0.0, 0.15}) p.hull_W.push_back(Eigen::Vector3d(centre.x(), centre.y(), z) + s * along);
  }
  p.area_m2 = 0.2 * 0.15;
  p.pixels = 1000;
  return p;
}

// The view's planes as odometry would put them: the truth moved by the inverse of `error`.
std::vector<perception::WorldPlane> Seen(const std::vector<perception::WorldPlane>& truth,
                                         const Pose2& error) {
  PoseCorrection c;
  c.valid = true;
  c.delta = error.Inverse();
  return Apply(c, truth);
}

TEST(RegisterToMap, RecoversTurnAndShiftFromTwoUprightFaces) {
  const std::vector<perception::WorldPlane> truth = {Upright({0.47, 0.0}, M_PI),
                                                     Upright({0.57, -0.135}, -M_PI / 2)};
  PlaneMap map;
  map.Add(truth, 0);
  const Pose2 error{{0.008, -0.006}, 0.7 * kDeg};
  const PoseCorrection dut = RegisterToMap(map, Seen(truth, error), {0.15, -0.45}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.matches, 2);
  EXPECT_TRUE(dut.constrained_x && dut.constrained_y);
  // Applying the correction to the seen planes gives the truth back.
  const auto fixed = Apply(dut, Seen(truth, error));
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((fixed[i].centroid_W - truth[i].centroid_W).norm(), 2e-4);
    EXPECT_GT(fixed[i].plane.normal.dot(truth[i].plane.normal), std::cos(0.01 * kDeg));
  }
}

TEST(RegisterToMap, OneFaceFixesOnlyWhatItObserves) {
  const std::vector<perception::WorldPlane> truth = {Upright({0.47, 0.0}, M_PI)};  // normal -X
  PlaneMap map;
  map.Add(truth, 0);
  const Pose2 error{{0.010, 0.020}, 0.0};
  const PoseCorrection dut = RegisterToMap(map, Seen(truth, error), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_TRUE(dut.constrained_x);
  EXPECT_FALSE(dut.constrained_y);
  EXPECT_NEAR(dut.delta.position_m.x(), 0.010, 1e-4);   // undone along the normal
  EXPECT_NEAR(dut.delta.position_m.y(), 0.0, 1e-3);     // left alone across it
}

TEST(RegisterToMap, NoMatchOrATooLargeCorrectionIsNotApplied) {
  PlaneMap map;
  map.Add({Upright({0.47, 0.0}, M_PI)}, 0);
  EXPECT_FALSE(RegisterToMap(map, {Upright({0.47, 0.0}, M_PI / 2)}, {0, 0}, {}).valid);
  RegistrationConfig tight;
  tight.max_shift_m = 0.005;
  const PoseCorrection big =
      RegisterToMap(map, Seen({Upright({0.47, 0.0}, M_PI)}, Pose2{{0.03, 0}, 0}), {0, 0}, tight);
  EXPECT_FALSE(big.valid);
  EXPECT_EQ(big.matches, 1);
}

}  // namespace
}  // namespace planegrip::mapping
