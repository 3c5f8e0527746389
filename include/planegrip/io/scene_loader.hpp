#pragma once

#include <string>

#include "planegrip/mission/mission.hpp"
#include "planegrip/sim/depth_sensor.hpp"
#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/tracked_base.hpp"

namespace planegrip::io {

/// A true face of a scene's object as the grip planner takes it (for planning from the truth:
/// tests, benchmarks, `planegrip plan-grip --scene`).
inline planning::GripFace ToGripFace(const sim::SceneFace& face) {
  return {face.name, face.normal_W, face.centre_W, face.outline_W, face.area_m2};
}

/// Reads a scene file (docs/scenes.md):
///   object: {shape: box | prism | polyhedron, size_m: [l, w, h] (box),
///            prism: {sides, circumradius_m, height_m}, vertices_m: [[x, y, z], ...]
///            (polyhedron), position_m: [x, y], yaw_deg, mass_kg, friction}
///   robot: {start: {x_m, y_m, yaw_deg}}
///   seed: 1
/// Every key but object.shape has a default. Unknown keys, wrong types, non-positive sizes,
/// a prism of fewer than 3 sides, a polyhedron of fewer than 4 points or with z < 0, are
/// errors naming the file and key.
sim::Scene LoadScene(const std::string& path);

/// A scene with the settings of a run in it (docs/scenes.md): besides the object, robot start
/// and seed, the robot description and the sensor file (paths relative to the scene file),
/// the time-of-flight noise, the base's slip, the mission's settings and the physics. Keys
/// left out keep the defaults of the structs below.
struct SceneSettings {
  sim::Scene scene;
  std::string robot_file;   ///< empty: the program's default URDF
  std::string sensor_file;  ///< empty: the program's default (the pico flex)
  sim::TofNoiseConfig noise;
  sim::SlipConfig slip;
  sim::PhysicsConfig physics;
  mission::MissionConfig mission;
};
SceneSettings LoadSceneSettings(const std::string& path);

}  // namespace planegrip::io
