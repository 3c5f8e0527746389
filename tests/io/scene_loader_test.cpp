#include "planegrip/io/scene_loader.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "planegrip/core/error.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

TEST(LoadScene, ReadsThePaperScene) {
  const sim::Scene dut =
      LoadScene(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml");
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
  const sim::Scene prism = LoadScene(
      dir.Write("p.yaml",
                "object: {shape: prism, prism: {sides: 6, circumradius_m: 0.13, height_m: 0.15},"
                " position_m: [0.6, 0.1], yaw_deg: 30}\nrobot: {start: {x_m: 0.1, yaw_deg: 5}}\n"));
  EXPECT_EQ(prism.object.shape, sim::ObjectShape::kPrism);
  EXPECT_EQ(prism.object.sides, 6);
  EXPECT_NEAR(prism.object.X_WO.yaw_rad, 30 * M_PI / 180, 1e-12);
  EXPECT_NEAR(prism.robot_start.yaw_rad, 5 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(prism.robot_start.position_m.x(), 0.1);
  const sim::Scene poly = LoadScene(dir.Write(
      "q.yaml",
      "object: {shape: polyhedron, vertices_m: [[0,0,0],[0.2,0,0],[0,0.2,0],[0,0,0.2]]}\n"));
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
  EXPECT_NE(error("object: {shape: box, size_m: [0.2, 0.1]}").find("3 numbers"), std::string::npos);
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

// Numbers out of any physical range, and YAML's .nan and .inf, are refused by key.
TEST(LoadScene, RefusesNonFiniteAndOutOfRangeNumbersByKey) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    return testing::InputErrorOf([&] { LoadScene(dir.Write("bad.yaml", text)); });
  };
  const std::pair<std::string, std::string> cases[] = {
      {"object: {shape: box, yaw_deg: .nan}", "'object.yaw_deg' must be a finite number"},
      {"object: {shape: box, yaw_deg: .inf}", "'object.yaw_deg' must be a finite number"},
      {"object: {shape: box, yaw_deg: 1e9}", "'object.yaw_deg' must be in [-360, 360]"},
      {"object: {shape: box, size_m: [1e300, 0.2, 0.2]}", "'object.size_m' must be in (0, 5] m"},
      {"object: {shape: box, size_m: [.nan, 0.2, 0.2]}", "'object.size_m' must hold finite"},
      {"object: {shape: box, position_m: [1e6, 0]}", "'object.position_m' must be within 100 m"},
      {"object: {shape: box, mass_kg: .inf}", "'object.mass_kg' must be a finite number"},
      {"object: {shape: box}\nrobot: {start: {x_m: .nan}}", "'robot.start.x_m' must be a finite"},
      {"object: {shape: box}\nrobot: {start: {y_m: 1000}}", "'robot.start.y_m' must be in"},
      {"object: {shape: box}\nrobot: {start: {yaw_deg: -.inf}}", "'robot.start.yaw_deg'"},
      {"object: {shape: polyhedron, vertices_m: [[0,0,0],[1,0,0],[0,1,0],[0,0,1e9]]}",
       "each within 5 m"},
      {"object: {shape: box, mass_kg: 1e-30}", "'object.mass_kg' must be in [0.001, 100]"},
      {"object: {shape: box, friction: 1e-9}", "'object.friction' must be in [0.01, 5]"},
      // Degenerate solids: a sheet, a stick, a repeated point, a sliver of a micrometre.
      {"object: {shape: polyhedron, vertices_m: [[0,0,0],[0.1,0,0],[0,0.1,0],[0.1,0.1,0]]}",
       "spans no solid: its hull is 0 mm thick"},
      {"object: {shape: polyhedron, vertices_m: [[0,0,0],[0,0,0.05],[0,0,0.1],[0,0,0.15]]}",
       "spans no solid"},
      {"object: {shape: polyhedron, vertices_m: [[0,0,0],[0.1,0,0],[0,0.1,0],[0.1,0,0]]}",
       "point 3 repeats point 1"},
      {"object: {shape: polyhedron, vertices_m: [[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,0.004]]}",
       "mm thick (coplanar or collinear points?), at least 5 mm"},
  };
  for (const auto& [text, expected] : cases) {
    EXPECT_NE(error(text).find(expected), std::string::npos) << text << ": " << error(text);
  }
  // At most 200 vertices: 201 are refused before any hull is built.
  std::string many = "object: {shape: polyhedron, vertices_m: [";
  for (int i = 0; i < 201; ++i) {
    many += (i ? ", [" : "[") + std::to_string(std::cos(i)) + ", " + std::to_string(std::sin(i)) +
            ", " + std::to_string(0.001 * i) + "]";
  }
  many += "]}";
  EXPECT_NE(error(many).find("4 to 200 points"), std::string::npos) << error(many);
}

TEST(LoadSceneSettings, ReadsTheRunSettingsAndKeepsDefaultsForTheRest) {
  testing::TempDir dir;
  dir.Write("cam.yaml", "");  // only needs to exist here
  std::filesystem::create_directories(dir.File("robots"));
  dir.Write("robots/r.urdf", "");
  const SceneSettings dut = LoadSceneSettings(
      dir.Write("s.yaml",
                "object: {shape: box}\n"
                "robot: {description: robots/r.urdf}\n"
                "sensor: cam.yaml\n"
                "noise: {enabled: false, relative_sigma: 0.02, grazing_limit_deg: 70}\n"
                "slip: {distance_scale_sigma: 0.0, drift_sigma_deg_per_m: 0.5}\n"
                "mission: {order: OQP, pose_correction: false, squeeze_force_n: 20, carry_m: 0.5,"
                " reach_past_m: 0.03}\n"
                "physics: {timestep_s: 0.002, servo_stiffness_nm_per_rad: 60}\n"));
  EXPECT_EQ(dut.robot_file, dir.File("robots/r.urdf"));
  EXPECT_EQ(dut.sensor_file, dir.File("cam.yaml"));
  EXPECT_FALSE(dut.noise.enabled);
  EXPECT_DOUBLE_EQ(dut.noise.relative_sigma, 0.02);
  EXPECT_NEAR(dut.noise.grazing_limit_rad, 70 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(dut.noise.constant_sigma_m, sim::TofNoiseConfig{}.constant_sigma_m);
  EXPECT_DOUBLE_EQ(dut.slip.distance_scale_sigma, 0.0);
  EXPECT_NEAR(dut.slip.drift_sigma_rad_per_m, 0.5 * M_PI / 180, 1e-12);
  EXPECT_FALSE(dut.mission.right_first);
  EXPECT_FALSE(dut.mission.correct_poses);
  EXPECT_DOUBLE_EQ(dut.mission.motion.squeeze_force_n, 20.0);
  EXPECT_DOUBLE_EQ(dut.mission.motion.carry_m, 0.5);
  EXPECT_DOUBLE_EQ(dut.mission.grip.reach_past_m, 0.03);
  EXPECT_DOUBLE_EQ(dut.physics.timestep_s, 0.002);
  EXPECT_DOUBLE_EQ(dut.mission.motion.servo_stiffness_nm_per_rad, 60.0);  // follows the servos
  // Left out: the defaults.
  const SceneSettings plain = LoadSceneSettings(dir.Write("p.yaml", "object: {shape: box}\n"));
  EXPECT_TRUE(plain.robot_file.empty());
  EXPECT_TRUE(plain.mission.right_first);
  EXPECT_DOUBLE_EQ(plain.mission.grip.reach_past_m, mission::MissionConfig{}.grip.reach_past_m);
}

TEST(LoadSceneSettings, NamesTheKeyOfEveryMistake) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    return testing::InputErrorOf(
        [&] { LoadSceneSettings(dir.Write("bad.yaml", "object: {shape: box}\n" + text)); });
  };
  EXPECT_NE(error("noise: {sigma: 1}").find("noise.sigma"), std::string::npos);
  EXPECT_NE(error("noise: {relative_sigma: -1}").find("relative_sigma"), std::string::npos);
  EXPECT_NE(error("slip: {turn_scale_sigma: -0.1}").find("'slip'"), std::string::npos);
  EXPECT_NE(error("mission: {order: PQO}").find("mission.order"), std::string::npos);
  EXPECT_NE(error("mission: {squeeze_force_n: 0}").find("squeeze_force_n"), std::string::npos);
  EXPECT_NE(error("mission: {lift: 1}").find("mission.lift"), std::string::npos);
  EXPECT_NE(error("mission: {back_offs: 9}").find("mission.back_offs"), std::string::npos);
  EXPECT_NE(error("physics: {timestep_s: 1}").find("timestep_s"), std::string::npos);
  EXPECT_NE(error("sensor: nowhere.yaml").find("no such file"), std::string::npos);
  EXPECT_NE(error("robot: {description: nowhere.urdf}").find("robot.description"),
            std::string::npos);
  EXPECT_NE(error("gravity: 9.8").find("unknown key 'gravity'"), std::string::npos);
}

}  // namespace
}  // namespace planegrip::io
