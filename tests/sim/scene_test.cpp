#include "planegrip/sim/scene.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"

#include "planegrip/io/robot_loader.hpp"

namespace planegrip::sim {
namespace {

TEST(TrueFrontExtent, ThePaperBoxFromTheStart) {
  const ObjectSpec box;  // the defaults are the paper's box
  const FrontExtent dut = TrueFrontExtent(box, Pose2{});
  EXPECT_TRUE(dut.l_W.isApprox(Eigen::Vector2d(0.470, 0.135), 1e-12));
  EXPECT_TRUE(dut.r_W.isApprox(Eigen::Vector2d(0.470, -0.135), 1e-12));
  EXPECT_DOUBLE_EQ(dut.top_z_m, 0.150);
  EXPECT_DOUBLE_EQ(dut.bottom_z_m, 0.0);
}

TEST(TrueFrontExtent, FollowsTheFaceThatFacesTheRobot) {
  ObjectSpec box;
  box.X_WO.yaw_rad = M_PI / 2;  // now the 205 mm side faces the robot
  const FrontExtent dut = TrueFrontExtent(box, Pose2{});
  EXPECT_NEAR((dut.l_W - dut.r_W).norm(), 0.205, 1e-12);
  EXPECT_NEAR(dut.l_W.x(), 0.5725 - 0.135, 1e-12);
  EXPECT_GT(dut.l_W.y(), dut.r_W.y());
  // Seen from the other side, left and right swap with the face.
  const FrontExtent behind = TrueFrontExtent(ObjectSpec{}, Pose2{{1.2, 0.0}, M_PI});
  EXPECT_NEAR(behind.l_W.x(), 0.675, 1e-12);
  EXPECT_LT(behind.l_W.y(), behind.r_W.y());
}

TEST(ObjectVerticesInWorld, BuildsEachShape) {
  ObjectSpec prism;
  prism.shape = ObjectShape::kPrism;
  prism.sides = 6;
  prism.circumradius_m = 0.1;
  prism.X_WO = Pose2{{1.0, 2.0}, 0.0};
  const auto vertices = ObjectVerticesInWorld(prism);
  ASSERT_EQ(vertices.size(), 12u);
  for (const auto& v : vertices) {
    EXPECT_NEAR((v.head<2>() - Eigen::Vector2d(1.0, 2.0)).norm(), 0.1, 1e-12);
  }
  EXPECT_EQ(ObjectFootprint(prism).size(), 6u);
  ObjectSpec tetra;
  tetra.shape = ObjectShape::kPolyhedron;
  tetra.vertices_m = {{0, 0, 0}, {0.2, 0, 0}, {0, 0.2, 0}, {0.05, 0.05, 0.3}};
  tetra.X_WO = Pose2{};
  EXPECT_EQ(ObjectFootprint(tetra).size(), 3u);
  EXPECT_DOUBLE_EQ(TrueFrontExtent(tetra, Pose2{{-1, 0}, 0}).top_z_m, 0.3);
}

TEST(ConvexPolygonsOverlap, SeparatesOnAnyEdgeNormal) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto moved = [&](double x, double y) {
    std::vector<Eigen::Vector2d> p = square;
    for (auto& v : p) v += Eigen::Vector2d(x, y);
    return p;
  };
  EXPECT_TRUE(ConvexPolygonsOverlap(square, moved(0.5, 0.5)));
  EXPECT_FALSE(ConvexPolygonsOverlap(square, moved(1.0, 0.0)));  // touching edges
  EXPECT_FALSE(ConvexPolygonsOverlap(square, moved(2.0, 0.0)));
  // A cross: neither has a corner inside the other, and still they overlap.
  const std::vector<Eigen::Vector2d> wide = {{-1, 0.4}, {2, 0.4}, {2, 0.6}, {-1, 0.6}};
  EXPECT_TRUE(ConvexPolygonsOverlap(square, wide));
  // A diamond beside the square's corner: separated only by one of the diamond's edges.
  const std::vector<Eigen::Vector2d> diamond = {{1.6, 1.0}, {2.0, 1.4}, {1.6, 1.8}, {1.2, 1.4}};
  EXPECT_FALSE(ConvexPolygonsOverlap(square, diamond));
}

TEST(CheckSceneAgainstRobot, RefusesAnObjectOnTheRobotsStartByFile) {
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  Scene scene;  // the paper's box, 470 mm ahead: clear of the body
  EXPECT_NO_THROW(CheckSceneAgainstRobot(scene, robot, "paper.yaml"));
  scene.object.X_WO.position_m = {0.1, 0.0};  // on the body
  try {
    CheckSceneAgainstRobot(scene, robot, "on_robot.yaml");
    FAIL() << "accepted an object on the robot";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("on_robot.yaml: the object stands on the robot's start"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace planegrip::sim
