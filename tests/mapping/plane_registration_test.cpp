#include "planegrip/mapping/plane_registration.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
    for (double z : {0.0, 0.15})
      p.hull_W.push_back(Eigen::Vector3d(centre.x(), centre.y(), z) + s * along);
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
  EXPECT_EQ(dut.fixed_directions, 2);
  // Applying the correction to the seen planes gives the truth back.
  const auto fixed = Apply(dut, Seen(truth, error));
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((fixed[i].centroid_W - truth[i].centroid_W).norm(), 2e-4);
    EXPECT_GT(fixed[i].plane.normal.dot(truth[i].plane.normal), std::cos(0.01 * kDeg));
  }
}

// A face whose ends both ran out of the view: the planes fix only the motion along its normal.
perception::WorldPlane Cut(perception::WorldPlane p) {
  p.cut_lo = p.cut_hi = true;
  return p;
}

TEST(RegisterToMap, OneFaceSeenAloneFixesOnlyItsNormal) {
  const std::vector<perception::WorldPlane> truth = {Cut(Upright({0.47, 0.0}, M_PI))};  // -X
  PlaneMap map;
  map.Add(truth, 0);
  const Pose2 error{{0.010, 0.020}, 0.0};
  const PoseCorrection dut = RegisterToMap(map, Seen(truth, error), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.fixed_directions, 1);
  EXPECT_EQ(dut.edges, 0);
  EXPECT_NEAR(std::abs(dut.refused_along.y()), 1.0, 1e-9);  // along the face: refused
  EXPECT_NEAR(dut.delta.position_m.x(), 0.010, 1e-4);       // undone along the normal
  EXPECT_NEAR(dut.delta.position_m.y(), 0.0, 1e-9);         // left to odometry across it
  // Its uncertainty: the plane's sigma along the normal, none claimed along the face.
  EXPECT_NEAR(std::sqrt(dut.shift_covariance(0, 0)), RegistrationConfig{}.plane_sigma_m, 1e-6);
  EXPECT_NEAR(dut.shift_covariance(1, 1), 0.0, 1e-12);
}

TEST(RegisterToMap, AFaceWithBothEdgesSeenFixesBothDirections) {
  const std::vector<perception::WorldPlane> truth = {Upright({0.47, 0.0}, M_PI)};
  PlaneMap map;
  map.Add(truth, 0);
  const Pose2 error{{0.010, 0.020}, 0.0};
  const PoseCorrection dut = RegisterToMap(map, Seen(truth, error), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.fixed_directions, 2);
  EXPECT_EQ(dut.edges, 2);
  EXPECT_NEAR(dut.delta.position_m.x(), 0.010, 1e-6);
  EXPECT_NEAR(dut.delta.position_m.y(), 0.020, 1e-6);
  // Two edges of sigma 6 mm: 6 / sqrt(2) mm along the face.
  EXPECT_NEAR(std::sqrt(dut.shift_covariance(1, 1)), 0.006 / std::sqrt(2.0), 1e-6);
}

TEST(RegisterToMap, OneEdgeCutStillFixesTheFaceByTheOther) {
  perception::WorldPlane face = Upright({0.47, 0.0}, M_PI);
  face.cut_hi = true;
  PlaneMap map;
  map.Add({face}, 0);
  const PoseCorrection dut =
      RegisterToMap(map, Seen({face}, Pose2{{0.0, -0.015}, 0.0}), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.edges, 1);
  EXPECT_NEAR(dut.delta.position_m.y(), -0.015, 1e-6);
}

TEST(RegisterToMap, TwoParallelFacesFixOnlyTheirNormal) {
  // The front and the back of a box, their ends cut: both say where x is, nothing says y.
  const std::vector<perception::WorldPlane> truth = {Cut(Upright({0.47, 0.0}, M_PI)),
                                                     Cut(Upright({0.675, 0.0}, 0.0))};
  PlaneMap map;
  map.Add(truth, 0);
  const PoseCorrection dut =
      RegisterToMap(map, Seen(truth, Pose2{{-0.012, 0.03}, 0.0}), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.matches, 2);
  EXPECT_EQ(dut.fixed_directions, 1);
  EXPECT_NEAR(dut.delta.position_m.x(), -0.012, 1e-6);
  EXPECT_NEAR(dut.delta.position_m.y(), 0.0, 1e-9);
  // Two planes: the sigma over sqrt(2) along x.
  EXPECT_NEAR(std::sqrt(dut.shift_covariance(0, 0)), 0.003 / std::sqrt(2.0), 1e-6);
}

TEST(RegisterToMap, AFaceAndTheFloorAreOneFace) {
  // The floor is level: it is no match (it fixes nothing of a planar pose).
  perception::WorldPlane floor;
  floor.plane.normal = Eigen::Vector3d::UnitZ();
  floor.plane.offset_m = 0.0;
  floor.centroid_W = Eigen::Vector3d(0.4, 0.0, 0.0);
  for (const auto& [x, y] : {std::pair{0.2, -0.5}, {0.9, -0.5}, {0.9, 0.5}, {0.2, 0.5}}) {
    floor.hull_W.emplace_back(x, y, 0.0);
  }
  floor.area_m2 = 0.7;
  const std::vector<perception::WorldPlane> truth = {Cut(Upright({0.47, 0.0}, M_PI)), floor};
  PlaneMap map;
  map.Add(truth, 0);
  const PoseCorrection dut =
      RegisterToMap(map, Seen(truth, Pose2{{0.01, 0.02}, 1.0 * kDeg}), {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.matches, 1);
  EXPECT_EQ(dut.fixed_directions, 1);
  EXPECT_NEAR(dut.delta.yaw_rad, 1.0 * kDeg, 1e-6);
  // Only the floor: nothing to register.
  const PoseCorrection floor_only = RegisterToMap(map, {floor}, {0.0, 0.0}, {});
  EXPECT_FALSE(floor_only.valid);
  EXPECT_EQ(floor_only.matches, 0);
  EXPECT_FALSE(floor_only.refusal.empty());
}

// The upright face at x = 0.47 (normal -X: along it is -Y) seen with its ends at y_lo and
// y_hi, measured (has_ends).
perception::WorldPlane WithEnds(perception::WorldPlane p, double y_a, double y_b) {
  p.has_ends = true;
  p.end_lo_W = Eigen::Vector3d(0.47, y_a, 0.1);
  p.end_hi_W = Eigen::Vector3d(0.47, y_b, 0.1);
  return p;
}

TEST(RegisterToMap, AnEdgeFarFromTheMapsIsNotUsed) {
  // The map's face spans y in [-0.1, 0.1]. Seen 10 mm to -Y, but with one end 100 mm past
  // the corner (floor pixels along the crease, say): that end is beyond the edge tolerance,
  // and the other end decides.
  PlaneMap map;
  map.Add({Upright({0.47, 0.0}, M_PI)}, 0);
  const perception::WorldPlane seen = WithEnds(Upright({0.47, -0.01}, M_PI), 0.09, -0.21);
  const PoseCorrection dut = RegisterToMap(map, {seen}, {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.edges, 1);
  EXPECT_NEAR(dut.delta.position_m.y(), 0.01, 1e-6);
  // Both ends are recorded (along the face, -Y): the near one used, the far one not.
  ASSERT_EQ(dut.edge_matches.size(), 2u);
  EXPECT_FALSE(dut.edge_matches[0].high_end);
  EXPECT_NEAR(dut.edge_matches[0].residual_m, -0.01, 1e-9);
  EXPECT_TRUE(dut.edge_matches[0].used);
  EXPECT_TRUE(dut.edge_matches[1].high_end);
  EXPECT_NEAR(dut.edge_matches[1].residual_m, -0.11, 1e-9);
  EXPECT_FALSE(dut.edge_matches[1].used);
}

TEST(RegisterToMap, EdgesThatDisagreeAreNotUsed) {
  // Both ends within the tolerance, but the face 40 mm wider than the map's: one end is no
  // edge, and nothing says which. Neither is used: the shift along the face is refused.
  PlaneMap map;
  map.Add({Upright({0.47, 0.0}, M_PI)}, 0);
  const perception::WorldPlane seen = WithEnds(Upright({0.47, -0.01}, M_PI), 0.09, -0.15);
  const PoseCorrection dut = RegisterToMap(map, {seen}, {0.0, 0.0}, {});
  ASSERT_TRUE(dut.valid);
  EXPECT_EQ(dut.edges, 0);
  EXPECT_EQ(dut.fixed_directions, 1);
  EXPECT_NEAR(dut.delta.position_m.y(), 0.0, 1e-9);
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

namespace planegrip::mapping {
namespace {

// A direction counts as fixed when the measurements' information along it gives a standard
// deviation of at most max_std_m: a face whose offset sigma is 0.9 x max_std fixes its normal,
// one of 1.1 x max_std fixes nothing (tests that bite: the information's test, issue 35).
TEST(RegisterToMap, ADirectionIsFixedOnlyWithinMaxStd) {
  perception::WorldPlane face;
  face.plane.normal = Eigen::Vector3d(-1.0, 0.0, 0.0);
  face.centroid_W = Eigen::Vector3d(0.47, 0.0, 0.075);
  face.plane.offset_m = -face.plane.normal.dot(face.centroid_W);
  for (double s : {-0.1, 0.1}) {
    for (double z : {0.0, 0.15}) face.hull_W.emplace_back(0.47, s, z);
  }
  face.area_m2 = 0.03;
  face.pixels = 1000;
  face.cut_lo = face.cut_hi = true;
  PlaneMap map;
  map.Add({face}, 0);
  perception::WorldPlane seen = face;
  seen.centroid_W.x() += 0.005;
  for (auto& h : seen.hull_W) h.x() += 0.005;
  seen.plane.offset_m = -seen.plane.normal.dot(seen.centroid_W);
  for (const double k : {0.9, 1.1}) {
    RegistrationConfig config;
    config.plane_sigma_m = k * config.max_std_m;
    const PoseCorrection dut = RegisterToMap(map, {seen}, {0.0, 0.0}, config);
    EXPECT_EQ(dut.fixed_directions, k < 1.0 ? 1 : 0) << k;
    EXPECT_EQ(dut.valid, k < 1.0) << k << ": " << dut.refusal;
    if (k < 1.0) {
      EXPECT_NEAR(dut.delta.position_m.x(), -0.005, 1e-4);
    }
  }
}

}  // namespace
}  // namespace planegrip::mapping
