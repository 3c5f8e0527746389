// What a held object's weight does to the hands: the expectation the physics judge's
// clearances are tested against.
#pragma once

#include <algorithm>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/planning/grip_motion.hpp"

namespace planegrip::testing {

/// How far an object of `mass_kg` held in both hands lowers them at the motion's contact
/// posture: each hand carries m g / 2 through servos of the motion's stiffness k (each
/// joint), which gives (J J^T)_zz / k metres per newton at the tip (J: the tip's Jacobian).
/// The larger of the two hands.
inline double LoadSag(const kinematics::RobotModel& robot, const planning::GripMotion& motion,
                      double mass_kg) {
  double sag = 0.0;
  for (int leg : {robot.left_hand, robot.right_hand}) {
    const auto& q = leg == robot.left_hand ? motion.contact.left : motion.contact.right;
    const Eigen::Matrix<double, 3, 4> J = planning::TipJacobian(robot.legs[leg], q);
    sag = std::max(sag, 0.5 * mass_kg * 9.81 * (J * J.transpose())(2, 2) /
                            motion.config.servo_stiffness_nm_per_rad);
  }
  return sag;
}

}  // namespace planegrip::testing
