#pragma once

#include <string>

#include "planegrip/kinematics/robot_model.hpp"

namespace planegrip::io {

/// Loads a robot from a URDF (urdfdom). It must have: a `base_link` (frame B); a `body` link
/// with a box collision (the body's size); two links named `*_hand_tip` (the gripping legs)
/// and any number named `*_foot`, each the tip of a leg of exactly four actuated revolute
/// joints in planegrip's closed-form order (hip yaw about Z, shoulder and elbow pitch about
/// one horizontal axis, wrist yaw about Z) with the wrist kept level by mimic joints; and a
/// `depth_camera_optical` link (frame C). Throws InputError naming the file, leg and joint
/// when anything is missing or differs.
kinematics::RobotModel LoadRobotModel(const std::string& urdf_path);

}  // namespace planegrip::io
