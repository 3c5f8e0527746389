#include "planegrip/sim/depth_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/core/error.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/sim/sim_robot.hpp"
#include "support/synthetic_scene.hpp"

namespace planegrip::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

sensor::PinholeCamera PicoFlex() { return sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg); }

// A wall facing the camera, `distance` ahead along +X of W, the camera at the origin looking
// along +X, level.
std::vector<ConvexSolid> Wall(double distance) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(distance + 0.05, 0.0, 0.0);
  return {BoxSolid(X, Eigen::Vector3d(0.1, 20.0, 20.0), 7)};
}

const Eigen::Isometry3d kLevel = testing::LookingForward({0, 0, 0.5}, 0.0);

// Mean and standard deviation (m) of the valid pixels within `radius` of the image centre.
std::pair<double, double> CentreStats(const sensor::DepthImage& image, int radius) {
  double sum = 0, sum2 = 0;
  int count = 0;
  for (int v = image.height / 2 - radius; v <= image.height / 2 + radius; ++v) {
    for (int u = image.width / 2 - radius; u <= image.width / 2 + radius; ++u) {
      const uint16_t d = image.data[v * image.width + u];
      if (d == 0) continue;
      sum += d * 1e-3, sum2 += d * 1e-3 * d * 1e-3, ++count;
    }
  }
  const double mean = sum / count;
  return {mean, std::sqrt(std::max(0.0, sum2 / count - mean * mean))};
}

TEST(SimulatedDepthSensor, ExactDepthWhenFaultsAreOff) {
  TofNoiseConfig exact;
  exact.enabled = false;
  const SimulatedDepthSensor dut(PicoFlex(), exact);
  std::mt19937 rng(1);
  std::vector<int> surfaces;
  const sensor::DepthImage image = dut.Render(Wall(1.2), kLevel, &rng, &surfaces);
  // Planar depth: the same at every pixel of a wall facing the camera.
  for (uint16_t d : image.data) ASSERT_EQ(d, 1200);
  for (int s : surfaces) ASSERT_EQ(s, 7);
}

TEST(SimulatedDepthSensor, NoiseGrowsWithDistanceAsModelled) {
  const TofNoiseConfig noise;  // 1 mm + 1 % of the distance
  const SimulatedDepthSensor dut(PicoFlex(), noise);
  std::mt19937 rng(2);
  for (double distance : {1.0, 3.0}) {
    const auto [mean, sigma] = CentreStats(dut.Render(Wall(distance), kLevel, &rng), 30);
    const double expected = noise.constant_sigma_m + noise.relative_sigma * distance;
    EXPECT_NEAR(mean, distance, 0.002) << distance;
    EXPECT_NEAR(sigma, expected, 0.1 * expected) << distance;
  }
}

TEST(SimulatedDepthSensor, NoReturnBeyondRangeOrAtGrazingIncidence) {
  const SimulatedDepthSensor dut(PicoFlex(), TofNoiseConfig{});
  std::mt19937 rng(3);
  // A wall 5 m away, beyond the 4 m range: nothing above the horizon (the floor below it is
  // nearer and returns).
  const sensor::DepthImage far = dut.Render(Wall(5.0), kLevel, &rng);
  for (int v = 0; v < static_cast<int>(PicoFlex().cy_px); ++v) {
    for (int u = 0; u < far.width; ++u) ASSERT_EQ(far.data[v * far.width + u], 0) << u << ", " << v;
  }
  // The paper's mounting: the floor is seen ever more obliquely towards the top of the image.
  const Eigen::Isometry3d X_WC = testing::LookingForward({0.17, 0, 0.163}, 10 * kDeg);
  std::vector<int> surfaces;
  const sensor::DepthImage floor = dut.Render({}, X_WC, &rng, &surfaces);
  const int w = floor.width;
  EXPECT_GT(floor.data[(floor.height - 1) * w + w / 2], 0);  // the bottom row sees the floor
  // The centre row looks 10 deg below the horizon, so it meets the floor at 80 deg of
  // incidence; rows above it are more oblique and return nothing, although in range.
  const int v_grazing = static_cast<int>(PicoFlex().cy_px) - 5;
  EXPECT_EQ(floor.data[v_grazing * w + w / 2], 0);
}

TEST(SimulatedDepthSensor, FlyingPixelsOnlyAtDepthEdges) {
  TofNoiseConfig noise;
  noise.constant_sigma_m = 0.0005, noise.relative_sigma = 0.0;  // small noise: mixtures stand out
  const SimulatedDepthSensor dut(PicoFlex(), noise);
  std::vector<ConvexSolid> solids = Wall(2.0);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(1.0, 0.0, 0.5);
  solids.push_back(BoxSolid(X, Eigen::Vector3d(0.2, 0.4, 0.4), 9));  // 1 m nearer
  std::mt19937 rng(4);
  std::vector<int> surfaces;
  const sensor::DepthImage image = dut.Render(solids, kLevel, &rng, &surfaces);
  int flying = 0;
  for (int v = 1; v + 1 < image.height; ++v) {
    for (int u = 1; u + 1 < image.width; ++u) {
      const int s = surfaces[v * image.width + u];
      const double z = image.data[v * image.width + u] * 1e-3;
      // The wall and the box's front face are at planar depths 2.0 and 0.9 m.
      const bool off = (s == 7 && std::abs(z - 2.0) > 0.01) || (s == 9 && std::abs(z - 0.9) > 0.01);
      if (!off || z == 0.0) continue;
      ++flying;
      const bool at_edge =
          surfaces[v * image.width + u + 1] != s || surfaces[v * image.width + u - 1] != s ||
          surfaces[(v + 1) * image.width + u] != s || surfaces[(v - 1) * image.width + u] != s;
      EXPECT_TRUE(at_edge) << u << ", " << v;
    }
  }
  EXPECT_GT(flying, 20);  // about half of the box's outline
}

TEST(SimulatedDepthSensor, TheSameSeedGivesTheSameFrame) {
  const SimulatedDepthSensor dut(PicoFlex(), TofNoiseConfig{});
  std::mt19937 a(5), b(5), c(6);
  const auto wall = Wall(1.5);
  EXPECT_EQ(dut.Render(wall, kLevel, &a).data, dut.Render(wall, kLevel, &b).data);
  EXPECT_NE(dut.Render(wall, kLevel, &a).data, dut.Render(wall, kLevel, &c).data);
}

TEST(ObjectSolid, HitsBoxesPrismsAndPolyhedraWhereTheyAre) {
  ObjectSpec box;  // front face at x = 0.470
  EXPECT_NEAR(CastRay({ObjectSolid(box)}, false, {0, 0, 0.07}, {1, 0, 0}), 0.470, 1e-12);
  ObjectSpec prism;
  prism.shape = ObjectShape::kPrism;
  prism.sides = 6;
  prism.circumradius_m = 0.1;
  prism.X_WO = Pose2{{1.0, 0.0}, 0.0};  // a vertex points at the camera (angle 180 deg)
  int surface = 0;
  EXPECT_NEAR(CastRay({ObjectSolid(prism, 4)}, true, {0, 0, 0.05}, {1, 0, 0}, &surface), 0.9, 1e-9);
  EXPECT_EQ(surface, 4);
  ObjectSpec tetra;
  tetra.shape = ObjectShape::kPolyhedron;
  tetra.vertices_m = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0}, {0, 0, 0.2}, {0.02, 0.02, 0.02}};
  tetra.X_WO = Pose2{{1.0, 0.0}, 0.0};
  EXPECT_EQ(ObjectSolid(tetra).planes.size(), 4u);  // the inner point adds no face
  // The floor: straight down from 0.5 m.
  EXPECT_NEAR(CastRay({}, true, {0, 0, 0.5}, {0, 0, -1}, &surface), 0.5, 1e-12);
  EXPECT_EQ(surface, 1);
}

TEST(SimulatedDepthSensor, RejectsBadSettings) {
  TofNoiseConfig noise;
  noise.max_range_m = 0.05;
  EXPECT_THROW(SimulatedDepthSensor(PicoFlex(), noise), InputError);
  noise = {};
  noise.flying_pixel_probability = 2.0;
  EXPECT_THROW(SimulatedDepthSensor(PicoFlex(), noise), InputError);
}

}  // namespace
}  // namespace planegrip::sim

namespace planegrip::sim {
namespace {

TEST(RobotSolids, TheCameraSeesAnArmOnlyWhenItSwingsIntoTheView) {
  const kinematics::RobotModel model = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const sensor::PinholeCamera camera =
      sensor::CameraFromFov(224, 171, 60 * M_PI / 180, 45 * M_PI / 180);
  TofNoiseConfig exact;
  exact.enabled = false;
  const SimulatedDepthSensor sensor(camera, exact);
  const auto robot_pixels = [&](const kinematics::ArmPosture& arms) {
    std::mt19937 rng(1);
    std::vector<int> surfaces;
    sensor.Render(RobotSolids(model, Pose2{}, arms), kinematics::CameraPoseInWorld(model, Pose2{}),
                  &rng, &surfaces);
    int count = 0;
    for (int s : surfaces) count += s >= 10;  // RobotSolids' ids
    return count;
  };
  // Stowed (as the robot observes), the arms are outside the 60 x 45 deg view.
  EXPECT_EQ(robot_pixels(kinematics::StowedPosture()), 0);
  // The left arm swung 52 deg inward and level passes in front of the lens.
  kinematics::ArmPosture across = kinematics::StowedPosture();
  across.left = {-0.9, -0.3, 0.0, 0.0};
  EXPECT_GT(robot_pixels(across), 1000);
}

}  // namespace
}  // namespace planegrip::sim
