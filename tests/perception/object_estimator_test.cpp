#include "planegrip/perception/object_estimator.hpp"

#include <gtest/gtest.h>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/sim/depth_sensor.hpp"

namespace planegrip::perception {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The planes the robot at X_WB sees of `object`, through the URDF's camera and the
// simulated sensor (faults off, or the default time-of-flight faults).
std::vector<WorldPlane> View(const sim::ObjectSpec& object, const Pose2& X_WB, bool faults,
                             unsigned seed = 1) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const Eigen::Isometry3d X_WC = kinematics::CameraPoseInWorld(robot, X_WB);
  sim::TofNoiseConfig noise;
  noise.enabled = faults;
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  std::mt19937 rng(seed);
  const sensor::DepthImage depth =
      sim::SimulatedDepthSensor(camera, noise).Render({sim::ObjectSolid(object)}, X_WC, &rng);
  sensor::OrganizedCloud cloud;
  sensor::BackProject(depth, camera, 0.001, &cloud);
  PlaneDetection detection;
  PlaneDetector(DetectorPreset("paper")).Detect(cloud, &detection);
  return PlanesInWorld(detection, X_WC);
}

TEST(EstimateObject, ThePaperBoxFromO) {
  const ObjectEstimate dut = EstimateObject(View(sim::ObjectSpec{}, Pose2{}, false), Pose2{}, {});
  ASSERT_EQ(dut.status, ObjectStatus::kOk);
  EXPECT_NEAR(dut.width_m, 0.270, 0.010);
  EXPECT_NEAR(dut.height_m, 0.150, 0.005);
  EXPECT_NEAR(dut.l_W.x(), 0.470, 0.005);
  EXPECT_NEAR(dut.l_W.y(), 0.135, 0.010);  // l on the left (+Y)
  EXPECT_NEAR(dut.r_W.y(), -0.135, 0.010);
  EXPECT_NEAR(dut.bottom_z_m, 0.0, 0.003);
  EXPECT_GE(dut.faces.size(), 1u);
}

TEST(EstimateObject, WithTimeOfFlightNoiseTheWidthAndHeightHold) {
  // The paper measured 260.1 x 148.0 mm of its 270 x 150 mm box.
  for (unsigned seed : {1u, 2u, 3u}) {
    const ObjectEstimate dut =
        EstimateObject(View(sim::ObjectSpec{}, Pose2{}, true, seed), Pose2{}, {});
    ASSERT_EQ(dut.status, ObjectStatus::kOk) << seed;
    EXPECT_NEAR(dut.width_m, 0.270, 0.020) << seed;
    EXPECT_NEAR(dut.height_m, 0.150, 0.010) << seed;
  }
}

TEST(EstimateObject, ARotatedBoxOffTheCentreLine) {
  sim::ObjectSpec box;
  box.X_WO = Pose2{{0.60, 0.10}, 20 * kDeg};
  const ObjectEstimate dut = EstimateObject(View(box, Pose2{}, false), Pose2{}, {});
  ASSERT_EQ(dut.status, ObjectStatus::kOk);
  // The front face is the 270 mm one, turned by 20 deg.
  EXPECT_NEAR(dut.width_m, 0.270, 0.015);
  const Eigen::Vector2d edge = dut.l_W - dut.r_W;
  EXPECT_NEAR(std::atan2(edge.y(), edge.x()), 90 * kDeg + 20 * kDeg, 3 * kDeg);
}

TEST(EstimateObject, StatusesWithoutFloorOrObject) {
  EXPECT_EQ(EstimateObject({}, Pose2{}, {}).status, ObjectStatus::kNoFloor);
  // Only the floor: a box far out of range leaves nothing standing on it.
  sim::ObjectSpec far;
  far.X_WO.position_m = {8.0, 0.0};
  const ObjectEstimate dut = EstimateObject(View(far, Pose2{}, false), Pose2{}, {});
  EXPECT_EQ(dut.status, ObjectStatus::kNoObject);
  EXPECT_GE(dut.floor, 0);
}

}  // namespace
}  // namespace planegrip::perception
