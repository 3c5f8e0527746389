#include "planegrip/io/yaml_config.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

using testing::InputErrorOf;
const auto ErrorOf = InputErrorOf;

TEST(LoadDepthSensorConfig, ReadsTheShippedSensors) {
  const std::string dir = std::string(PLANEGRIP_SOURCE_DIR) + "/config/sensors/";
  const sensor::DepthSensorConfig pico = LoadDepthSensorConfig(dir + "pico_flex.yaml");
  EXPECT_EQ(pico.camera.width_px, 224);
  EXPECT_NEAR(pico.camera.fx_px, 112.0 / std::tan(30.0 * M_PI / 180), 1e-9);
  EXPECT_TRUE(pico.has_noise);
  EXPECT_DOUBLE_EQ(pico.noise.linear, 0.01);
  const sensor::DepthSensorConfig box = LoadDepthSensorConfig(dir + "kinect_box.yaml");
  EXPECT_DOUBLE_EQ(box.camera.fx_px, 525);
  EXPECT_DOUBLE_EQ(box.camera.cx_px, 320);
  const sensor::DepthSensorConfig milk = LoadDepthSensorConfig(dir + "kinect_milk.yaml");
  EXPECT_DOUBLE_EQ(milk.camera.cx_px, 319.5);
}

TEST(LoadDepthSensorConfig, NamesTheFileAndKeyOfEveryMistake) {
  testing::TempDir dir;
  const auto load = [&](const std::string& text) {
    return ErrorOf([&] { LoadDepthSensorConfig(dir.Write("s.yaml", text)); });
  };
  EXPECT_NE(load("camera: {width_px: 4}").find("camera.height_px"), std::string::npos);
  EXPECT_NE(load("camera: {width_px: 4, height_px: 4, fx_px: 1, fy_px: 1, cx_px: 1, cy_px: 1, "
                 "colour: red}")
                .find("camera.colour"),
            std::string::npos);
  EXPECT_NE(load("camera: {width_px: 4, height_px: 4}").find("exactly one"), std::string::npos);
  EXPECT_NE(load("camera: {width_px: 4, height_px: 4, fx_px: -1, fy_px: 1, cx_px: 1, cy_px: 1}")
                .find("camera.fx_px"),
            std::string::npos);
  EXPECT_NE(load("camera: {width_px: four, height_px: 4}").find("camera.width_px"),
            std::string::npos);
  EXPECT_NE(load("camera: [1, 2]").find("'camera' must be a map"), std::string::npos);
  EXPECT_NE(load("sensor: {}").find("unknown key 'sensor'"), std::string::npos);
  EXPECT_NE(load("camera: {width_px: 4").find("not valid YAML"), std::string::npos);
  EXPECT_NE(load("").find("s.yaml"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadDepthSensorConfig(dir.File("missing.yaml")); }).find("missing.yaml"),
            std::string::npos);
}

TEST(LoadDetectorConfig, OverridesOnlyTheGivenKeysAndRoundTrips) {
  testing::TempDir dir;
  perception::PlaneDetectorConfig base;
  base.cell_size_px = 7;
  base.grow_pixels = true;
  const perception::PlaneDetectorConfig dut = LoadDetectorConfig(
      dir.Write("d.yaml",
                "detector:\n  normal_tolerance_deg: 20\n  leftover_min_pixels: 40\n"
                "  fit_interior_pixels: true\n  split_creases: true\n  split_gain: 0.5\n"
                "  noise: {linear: 0.02}\n"),
      base);
  EXPECT_EQ(dut.cell_size_px, 7);
  EXPECT_TRUE(dut.grow_pixels);
  EXPECT_EQ(dut.leftover_min_pixels, 40);
  EXPECT_TRUE(dut.fit_interior_pixels);
  EXPECT_TRUE(dut.split_creases);
  EXPECT_DOUBLE_EQ(dut.split_gain, 0.5);
  EXPECT_NEAR(dut.normal_tolerance_rad, 20 * M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(dut.noise.linear, 0.02);
  EXPECT_DOUBLE_EQ(dut.noise.constant_m, base.noise.constant_m);

  const perception::PlaneDetectorConfig again =
      LoadDetectorConfig(dir.Write("dump.yaml", DetectorConfigToYaml(dut)));
  EXPECT_EQ(again.cell_size_px, 7);
  EXPECT_NEAR(again.normal_tolerance_rad, dut.normal_tolerance_rad, 1e-9);
  EXPECT_DOUBLE_EQ(again.noise.linear, 0.02);
  EXPECT_EQ(again.refine_boundaries, dut.refine_boundaries);
  EXPECT_TRUE(again.grow_pixels);
  EXPECT_EQ(again.leftover_min_pixels, 40);
  EXPECT_TRUE(again.fit_interior_pixels);
}

TEST(LoadDetectorConfig, RejectsUnknownKeysAndOutOfRangeValues) {
  testing::TempDir dir;
  const auto load = [&](const std::string& text) {
    return ErrorOf([&] { LoadDetectorConfig(dir.Write("d.yaml", text)); });
  };
  EXPECT_NE(load("detector: {cell_size: 5}").find("detector.cell_size"), std::string::npos);
  EXPECT_NE(load("detector: {cell_size_px: 1}").find("cell_size_px"), std::string::npos);
  EXPECT_NE(load("detector: {normal_tolerance_deg: 95}").find("normal_tolerance_deg"),
            std::string::npos);
  EXPECT_NE(load("detector: {noise: {linear: -1}}").find("noise"), std::string::npos);
  EXPECT_NE(load("cells: 5").find("unknown key 'cells'"), std::string::npos);
}

}  // namespace
}  // namespace planegrip::io
