#include "planegrip/planning/observation_planner.hpp"

#include <gtest/gtest.h>

#include <random>

#include "planegrip/core/error.hpp"

namespace planegrip::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The paper's box (Section 4.2): front face at x = 470 mm, from y = -135 to 135 mm, 150 mm high.
ObjectExtent PaperBox() { return {{0.470, 0.135}, {0.470, -0.135}, 0.150, 0.0}; }

TEST(PlanObservations, ReproducesSection42) {
  const ObservationPlan dut = PlanObservations(PaperBox(), ObservationPlannerConfig{});
  ASSERT_EQ(dut.status, ObservationStatus::kOk) << dut.message;
  EXPECT_NEAR(dut.width_m, 0.270, 1e-12);
  EXPECT_NEAR(dut.height_m, 0.150, 1e-12);
  EXPECT_NEAR(dut.d_b_m, 0.2759, 0.0001);  // paper: 275.9 mm
  EXPECT_NEAR(dut.d_h_m, 0.1268, 0.0001);  // paper: 126.8 mm
  EXPECT_TRUE(std::isinf(dut.d_t_m));      // paper: infinity
  EXPECT_FALSE(dut.fallback);
  EXPECT_DOUBLE_EQ(dut.d_m, dut.d_b_m);
  // Reading notes: C_r = (274.94, -330.06), C_l = (274.94, 330.06).
  EXPECT_NEAR(dut.sensor_right_W.x(), 0.27494, 0.00001);
  EXPECT_NEAR(dut.sensor_right_W.y(), -0.33006, 0.00001);
  EXPECT_NEAR(dut.sensor_left_W.y(), 0.33006, 0.00001);
  // Paper: P = (154.7, -450.3) mm at 45 deg, Q = (154.7, 450.3) mm at -45 deg.
  EXPECT_NEAR(dut.right.position_m.x(), 0.1547, 0.0001);
  EXPECT_NEAR(dut.right.position_m.y(), -0.4503, 0.0001);
  EXPECT_NEAR(dut.right.yaw_rad / kDeg, 45.0, 0.1);
  EXPECT_NEAR(dut.left.position_m.x(), 0.1547, 0.0001);
  EXPECT_NEAR(dut.left.position_m.y(), 0.4503, 0.0001);
  EXPECT_NEAR(dut.left.yaw_rad / kDeg, -45.0, 0.1);
  EXPECT_TRUE(dut.check_right.ok());
  EXPECT_TRUE(dut.check_left.ok());
}

TEST(PlanObservations, ResultsRotateAndMoveWithTheObject) {
  const ObservationPlan reference = PlanObservations(PaperBox(), ObservationPlannerConfig{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), offset(-2.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose2 X{{offset(rng), offset(rng)}, angle(rng)};
    ObjectExtent moved = PaperBox();
    moved.l_W = X * moved.l_W;
    moved.r_W = X * moved.r_W;
    const ObservationPlan dut = PlanObservations(moved, ObservationPlannerConfig{});
    ASSERT_EQ(dut.status, ObservationStatus::kOk);
    EXPECT_NEAR(dut.d_m, reference.d_m, 1e-12);
    EXPECT_LT((dut.right.position_m - X * reference.right.position_m).norm(), 1e-9);
    EXPECT_LT((dut.left.position_m - X * reference.left.position_m).norm(), 1e-9);
    EXPECT_NEAR(WrapAngle(dut.right.yaw_rad - reference.right.yaw_rad - X.yaw_rad), 0.0, 1e-9);
    EXPECT_NEAR(WrapAngle(dut.left.yaw_rad - reference.left.yaw_rad - X.yaw_rad), 0.0, 1e-9);
  }
}

TEST(PlanObservations, WideObjectIsLimitedByTheHorizontalViewAndThePitchIsChecked) {
  ObjectExtent wide = PaperBox();
  wide.l_W.y() = 0.5, wide.r_W.y() = -0.5;  // 1 m wide: D_h = 469.7 mm > D_b
  const ObservationPlan dut = PlanObservations(wide, ObservationPlannerConfig{});
  EXPECT_NEAR(dut.d_h_m, 1.0 * std::sin(166 * kDeg) / std::sin(31 * kDeg), 1e-12);
  EXPECT_DOUBLE_EQ(dut.d_m, dut.d_h_m);
  // Eq. (5) in the floor plane: the far end point lies exactly theta_h off the axis.
  const Eigen::Vector2d to_far_end = wide.l_W - dut.sensor_right_W;
  EXPECT_NEAR(std::acos(to_far_end.normalized().dot(dut.right.Heading())), 31 * kDeg, 1e-9);
  // Through the pitched sensor the far top corner is a little further out: the check says so.
  EXPECT_GT(dut.check_right.max_horizontal_angle_rad, 31 * kDeg);
  EXPECT_EQ(dut.status, ObservationStatus::kViewCheckFailed);
  EXPECT_FALSE(dut.check_right.front_in_horizontal_fov);
  EXPECT_NE(dut.message.find("horizontal field of view"), std::string::npos);
}

TEST(PlanObservations, TopOutOfReachFallsBackAndSaysWhichViewFails) {
  // Pitched 30 deg down with a 45 deg view: the top of the view points down, so beyond
  // D_t = (H_s - H_o) tan(90 - 30 + 22.5 deg) the box's top leaves the view.
  ObservationPlannerConfig config;
  config.sensor_pitch_rad = 30 * kDeg;
  const ObservationPlan dut = PlanObservations(PaperBox(), config);
  EXPECT_NEAR(dut.d_t_m, 0.013 * std::tan(82.5 * kDeg), 1e-9);
  EXPECT_TRUE(dut.fallback);
  EXPECT_NEAR(dut.d_m, 0.5 * (dut.d_b_m + dut.d_h_m), 1e-12);
  EXPECT_EQ(dut.status, ObservationStatus::kViewCheckFailed);
  EXPECT_FALSE(dut.check_right.height_in_vertical_fov);
  EXPECT_NE(dut.message.find("vertical field of view"), std::string::npos) << dut.message;
}

TEST(PlanObservations, ObjectTallerThanTheSensorNeedsDistance) {
  ObjectExtent tall = PaperBox();
  tall.top_z_m = 0.40;  // above the 163 mm sensor; the view's top points 12.5 deg up
  const ObservationPlan dut = PlanObservations(tall, ObservationPlannerConfig{});
  EXPECT_TRUE(dut.d_t_is_lower_bound);
  EXPECT_NEAR(dut.d_t_m, 0.237 / std::tan(12.5 * kDeg), 1e-9);
  EXPECT_GE(dut.d_m, dut.d_t_m);
  EXPECT_TRUE(dut.check_right.height_in_vertical_fov);

  ObservationPlannerConfig down;
  down.sensor_pitch_rad = 30 * kDeg;
  EXPECT_EQ(PlanObservations(tall, down).status, ObservationStatus::kTopNeverInView);
}

TEST(PlanObservations, NoWidthOrHeightIsAStatusNotACrash) {
  ObjectExtent flat = PaperBox();
  flat.top_z_m = 0.0;
  EXPECT_EQ(PlanObservations(flat, {}).status, ObservationStatus::kInvalidExtent);
  ObjectExtent point = PaperBox();
  point.l_W = point.r_W;
  EXPECT_EQ(PlanObservations(point, {}).status, ObservationStatus::kInvalidExtent);
}

TEST(PlanObservations, RejectsABadConfig) {
  ObservationPlannerConfig config;
  config.phi_rad = 60 * kDeg;
  EXPECT_THROW(PlanObservations(PaperBox(), config), InputError);
  config = {};
  config.vertical_fov_rad = 0.0;
  EXPECT_THROW(PlanObservations(PaperBox(), config), InputError);
}

TEST(CheckView, FromTheStartThePaperBoxIsSeenWholeAndFromTooCloseItIsNot) {
  const ObservationPlannerConfig config;
  const ViewCheck start = CheckView(PaperBox(), Pose2{}, config);
  // The widest corner is a top one (13 mm below the sensor): 300 mm ahead of the sensor,
  // 135 mm to the side, in the view pitched 10 deg down.
  const double along = 0.300 * std::cos(10 * kDeg) + 0.013 * std::sin(10 * kDeg);
  EXPECT_NEAR(start.max_horizontal_angle_rad, std::atan2(0.135, along), 1e-9);
  EXPECT_TRUE(start.front_in_horizontal_fov);
  const ViewCheck close = CheckView(PaperBox(), Pose2{{0.20, 0.0}, 0.0}, config);
  EXPECT_FALSE(close.front_in_horizontal_fov);  // 100 mm from the face
  EXPECT_FALSE(close.height_in_vertical_fov);
  const ViewCheck behind = CheckView(PaperBox(), Pose2{{0.0, 0.0}, M_PI}, config);
  EXPECT_FALSE(behind.ok());
}

}  // namespace
}  // namespace planegrip::planning
