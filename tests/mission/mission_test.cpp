#include "planegrip/mission/mission.hpp"

#include <gtest/gtest.h>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::mission {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Outcome {
  MissionReport report;
  Pose2 final_truth;
  std::vector<Pose2> observed_from;
};

Outcome RunScene(const sim::Scene& scene, const MissionConfig& config = {}) {
  const kinematics::RobotModel model = io::LoadRobotModel(
      std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  sim::SimRobot robot(scene, model, camera, sim::TofNoiseConfig{}, sim::SlipConfig{});
  Outcome run;
  run.report = RunMission(&robot, model, camera, 0.001, config);
  run.final_truth = robot.truth();
  run.observed_from = robot.observed_from();
  return run;
}

TEST(RunMission, ThePaperSceneReachesTheGripPoseWithTheObjectMeasured) {
  sim::Scene scene;  // the paper's box and start
  scene.seed = 1;
  const Outcome run = RunScene(scene);
  const MissionReport& r = run.report;
  ASSERT_EQ(r.state, MissionState::kAtGripPose) << r.message;
  ASSERT_EQ(r.views.size(), 3u);
  EXPECT_EQ(r.views[1].name, "P");
  // The first view's estimate drives P and Q (paper: 260.1 x 148.0 mm of 270 x 150).
  EXPECT_NEAR(r.first_estimate.width_m, 0.270, 0.020);
  EXPECT_NEAR(r.first_estimate.height_m, 0.150, 0.010);
  EXPECT_NEAR(r.observation.right.yaw_rad, 45 * kDeg, 3 * kDeg);
  // The grip: the two side faces (normals along +-Y), from a pose near the X axis facing +X.
  ASSERT_EQ(r.grip.status, planning::GripStatus::kOk);
  EXPECT_GT(std::abs(r.grip_faces[r.grip.face_left].normal_W.y()), 0.95);
  EXPECT_GT(std::abs(r.grip_faces[r.grip.face_right].normal_W.y()), 0.95);
  EXPECT_NEAR(r.grip.X_WR.position_m.y(), 0.0, 0.03);
  EXPECT_NEAR(r.grip.X_WR.yaw_rad, 0.0, 3 * kDeg);
  // Where the robot really ended, after three moves of slip: within a few centimetres.
  EXPECT_LT((run.final_truth.position_m - r.grip.X_WR.position_m).norm(), 0.05);
  EXPECT_GT(r.compute_ms, 0.0);
}

TEST(RunMission, RegisteringPlanesToTheMapReducesThePoseError) {
  // The same seeds (the same slip) with and without plane registration: where the robot
  // believes it stands at R against where it really is.
  MissionConfig odometry_only;
  odometry_only.correct_poses = false;
  double with = 0.0, without = 0.0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    sim::Scene scene;
    scene.seed = seed;
    const Outcome corrected = RunScene(scene), raw = RunScene(scene, odometry_only);
    ASSERT_EQ(corrected.report.state, MissionState::kAtGripPose);
    ASSERT_EQ(raw.report.state, MissionState::kAtGripPose);
    with += (corrected.report.final_pose_believed.position_m - corrected.final_truth.position_m).norm();
    without += (raw.report.final_pose_believed.position_m - raw.final_truth.position_m).norm();
    EXPECT_TRUE(corrected.report.views[1].correction.valid);
  }
  EXPECT_LT(with, 0.8 * without);
}

sim::Scene Shipped(const std::string& name) {
  return io::LoadScene(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/" + name + ".yaml");
}

TEST(RunMission, TheShippedScenesReachTheGripPoseOrRefuseTheTooWideBox) {
  for (const char* name : {"rotated_box", "offset_box", "wide_box", "hex_prism"}) {
    const Outcome run = RunScene(Shipped(name));
    EXPECT_EQ(run.report.state, MissionState::kAtGripPose) << name << ": " << run.report.message;
  }
  const Outcome too_wide = RunScene(Shipped("too_wide_box"));
  EXPECT_EQ(too_wide.report.state, MissionState::kNoGrippablePair);
  EXPECT_EQ(too_wide.report.grip.status, planning::GripStatus::kTooWide);
  EXPECT_TRUE(too_wide.report.grip.candidates.empty());
  // Two seeds (from `trials --seed 1`) where the front face came out in two coplanar pieces,
  // which a planner once took for a pair; and more seeds: never a grip pose.
  for (unsigned seed : {2967378388u, 201519891u, 1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
    sim::Scene scene = Shipped("too_wide_box");
    scene.seed = seed;
    const Outcome run = RunScene(scene);
    EXPECT_EQ(run.report.state, MissionState::kNoGrippablePair) << seed;
    EXPECT_TRUE(run.report.grip.candidates.empty()) << seed;
  }
}

TEST(RunMission, ABoxTooWideToGripEndsWithoutAGripPose) {
  // 700 mm wide: wider than the view from O (which sees about 370 mm of it), so P and Q do
  // not show its sides, and wider than the hands' span anyway. Either way: no grip attempt.
  sim::Scene scene;
  scene.object.size_m.y() = 0.70;
  const Outcome run = RunScene(scene);
  EXPECT_EQ(run.report.state, MissionState::kNoGrippablePair) << run.report.message;
  EXPECT_TRUE(run.report.grip.candidates.empty());
}

TEST(RunMission, NoObjectInViewIsANamedEnd) {
  sim::Scene scene;
  scene.object.X_WO.position_m = {8.0, 0.0};  // beyond the sensor's range
  const Outcome run = RunScene(scene);
  EXPECT_EQ(run.report.state, MissionState::kNoObjectInView);
  EXPECT_EQ(run.report.views.size(), 1u);
}

}  // namespace
}  // namespace planegrip::mission
