#include "planegrip/io/scene_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "planegrip/core/error.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

TEST(LoadScene, ReadsThePaperScene) {
  const sim::Scene dut = LoadScene(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml");
  EXPECT_EQ(dut.name, "paper_box");
  EXPECT_EQ(dut.object.shape, sim::ObjectShape::kBox);
  EXPECT_TRUE(dut.object.size_m.isApprox(Eigen::Vector3d(0.205, 0.270, 0.150)));
  EXPECT_TRUE(dut.object.X_WO.position_m.isApprox(Eigen::Vector2d(0.5725, 0.0)));
  EXPECT_DOUBLE_EQ(dut.object.mass_kg, 0.4);
  EXPECT_EQ(dut.seed, 1u);
}

TEST(LoadScene, EveryShippedSceneLoads) {
  int scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    const sim::Scene scene = LoadScene(entry.path().string());
    EXPECT_EQ(scene.name, entry.path().stem().string());
    ++scenes;
  }
  EXPECT_GE(scenes, 6);
}

TEST(LoadScene, ReadsPrismsAndPolyhedra) {
  testing::TempDir dir;
  const sim::Scene prism = LoadScene(dir.Write(
      "p.yaml", "object: {shape: prism, prism: {sides: 6, circumradius_m: 0.13, height_m: 0.15},"
                " position_m: [0.6, 0.1], yaw_deg: 30}\nrobot: {start: {x_m: 0.1, yaw_deg: 5}}\n"));
  EXPECT_EQ(prism.object.shape, sim::ObjectShape::kPrism);
  EXPECT_EQ(prism.object.sides, 6);
  EXPECT_NEAR(prism.object.X_WO.yaw_rad, 30 * M_PI / 180, 1e-12);
  EXPECT_NEAR(prism.robot_start.yaw_rad, 5 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(prism.robot_start.position_m.x(), 0.1);
  const sim::Scene poly = LoadScene(dir.Write(
      "q.yaml", "object: {shape: polyhedron, vertices_m: [[0,0,0],[0.2,0,0],[0,0.2,0],[0,0,0.2]]}\n"));
  EXPECT_EQ(poly.object.vertices_m.size(), 4u);
}

TEST(LoadScene, NamesTheKeyOfEveryMistake) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    return testing::InputErrorOf([&] { LoadScene(dir.Write("bad.yaml", text)); });
  };
  EXPECT_NE(error("robot: {}").find("missing key 'object'"), std::string::npos);
  EXPECT_NE(error("object: {shape: sphere}").find("object.shape"), std::string::npos);
  EXPECT_NE(error("object: {shape: box, size_m: [0.2, -0.1, 0.1]}").find("object.size_m"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: box, size_m: [0.2, 0.1]}").find("3 numbers"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: box, colour: red}").find("object.colour"), std::string::npos);
  EXPECT_NE(error("object: {shape: box, size_mm: [1, 1, 1]}").find("object.size_mm"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: box, prism: {sides: 6}}").find("only for shape prism"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: prism, prism: {sides: 2}}").find("object.prism.sides"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: polyhedron, vertices_m: [[0,0,0],[1,0,0],[0,1,0],[0,0,-1]]}")
                .find("z >= 0"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: box, mass_kg: 0}").find("object.mass_kg"), std::string::npos);
  EXPECT_NE(error("object: {shape: box}\nrobot: {start: {x: 1}}").find("robot.start.x"),
            std::string::npos);
  EXPECT_NE(error("object: {shape: box}\nseed: -3").find("seed"), std::string::npos);
}

}  // namespace
}  // namespace planegrip::io
