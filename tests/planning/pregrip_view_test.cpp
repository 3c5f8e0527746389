#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/planning/observation_planner.hpp"

namespace planegrip::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The paper box's front face (x = 0.47 m, y in [-0.135, 0.135], 0.15 m high), facing -X.
FaceOutline Front(double half_width = 0.135) {
  FaceOutline f;
  f.normal_W = -Eigen::Vector3d::UnitX();
  for (double y : {-half_width, half_width}) {
    for (double z : {0.0, 0.15}) f.hull_W.emplace_back(0.47, y, z);
  }
  f.area_m2 = 2 * half_width * 0.15;
  return f;
}

// A side face (normal +Y), which a robot facing +X sees edge on.
FaceOutline Side() {
  FaceOutline f;
  f.normal_W = Eigen::Vector3d::UnitY();
  for (double x : {0.47, 0.675}) {
    for (double z : {0.0, 0.15}) f.hull_W.emplace_back(x, 0.135, z);
  }
  f.area_m2 = 0.205 * 0.15;
  return f;
}

ObservationPlannerConfig Sensor() {
  ObservationPlannerConfig c;  // the paper's mount: 0.163 m up, 0.170 m ahead, 10 deg down
  c.half_horizontal_fov_rad = 30.0 * kDeg;
  return c;
}

TEST(PlanPreGripView, BacksOffAlongTheHeadingUntilTheFrontIsSeenWhole) {
  const Pose2 R{{0.21, 0.0}, 0.0};
  const PreGripConfig config;
  const PreGripView g = PlanPreGripView(R, {Side(), Front()}, Sensor(), config);
  ASSERT_TRUE(g.ok) << g.message;
  EXPECT_EQ(g.face, 1);  // the front, not the side seen edge on
  EXPECT_NEAR(g.pose.position_m.y(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.pose.yaw_rad, 0.0);
  EXPECT_NEAR(R.position_m.x() - g.pose.position_m.x(), g.back_off_m, 1e-12);
  // Seen whole with the margin: the ends at most 27 deg off the axis, and no nearer pose
  // (one 5 mm step) would do.
  EXPECT_TRUE(g.check.ok());
  EXPECT_LE(g.check.max_horizontal_angle_rad, 27.0 * kDeg + 1e-9);
  const Pose2 nearer{{g.pose.position_m.x() + 0.005, 0.0}, 0.0};
  ObservationPlannerConfig narrowed = Sensor();
  narrowed.half_horizontal_fov_rad -= config.fov_margin_rad;
  ObjectExtent front{{0.47, 0.135}, {0.47, -0.135}, 0.15, 0.0};
  EXPECT_FALSE(CheckView(front, nearer, narrowed).ok());
  // By the geometry: the sensor 0.135 / tan 27 deg from the face, less what the pitch adds
  // at the top corners (within a step).
  const double sensor_x = g.pose.position_m.x() + 0.170;
  EXPECT_NEAR(0.47 - sensor_x, 0.135 / std::tan(27.0 * kDeg) / std::cos(10.0 * kDeg), 0.03);
}

TEST(PlanPreGripView, AWiderFaceNeedsAPoseFartherBack) {
  const Pose2 R{{0.21, 0.0}, 0.0};
  const PreGripView narrow = PlanPreGripView(R, {Front(0.10)}, Sensor(), {});
  const PreGripView wide = PlanPreGripView(R, {Front(0.20)}, Sensor(), {});
  ASSERT_TRUE(narrow.ok && wide.ok);
  EXPECT_GT(wide.back_off_m, narrow.back_off_m + 0.1);
}

TEST(PlanPreGripView, NoFaceTowardsTheRobotOrNoneSeenWholeIsNoView) {
  const Pose2 R{{0.21, 0.0}, 0.0};
  const PreGripView none = PlanPreGripView(R, {Side()}, Sensor(), {});
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("no face"), std::string::npos) << none.message;
  PreGripConfig short_reach;
  short_reach.max_back_off_m = 0.05;
  const PreGripView too_near = PlanPreGripView(R, {Front()}, Sensor(), short_reach);
  EXPECT_FALSE(too_near.ok);
  EXPECT_NE(too_near.message.find("whole"), std::string::npos) << too_near.message;
}

TEST(PlanPreGripView, BadSettingsAreNamed) {
  PreGripConfig bad;
  bad.max_views = -1;
  EXPECT_THROW(
      {
        try {
          ValidateConfig(bad);
        } catch (const std::exception& e) {
          EXPECT_NE(std::string(e.what()).find("max_views"), std::string::npos);
          throw;
        }
      },
      std::exception);
  bad = {};
  bad.max_back_off_m = NAN;
  EXPECT_ANY_THROW(ValidateConfig(bad));
}

}  // namespace
}  // namespace planegrip::planning
