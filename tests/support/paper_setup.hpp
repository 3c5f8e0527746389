// Test support: the paper's scene with its settings, the shipped robot and the shipped sensor,
// loaded as a run would load them (for tests that build a simulator themselves).
#pragma once

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/io/yaml_config.hpp"

namespace planegrip::testing {

struct PaperSetup {
  io::SceneSettings settings =
      io::LoadSceneSettings(PLANEGRIP_SOURCE_DIR "/config/scenes/paper_box.yaml");
  kinematics::RobotModel model =
      io::LoadRobotModel(PLANEGRIP_SOURCE_DIR "/config/robot/planegrip_quadruped.urdf");
  sensor::DepthSensorConfig sensor =
      io::LoadDepthSensorConfig(PLANEGRIP_SOURCE_DIR "/config/sensors/pico_flex.yaml");
};

}  // namespace planegrip::testing
