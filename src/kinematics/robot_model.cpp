#include "planegrip/kinematics/robot_model.hpp"

#include <algorithm>
#include <cmath>

namespace planegrip::kinematics {

ArmPosture StowedPosture() {
  // Hip straight ahead, upper arm raised 80 deg, forearm folded 57 deg below level: for
  // planegrip's legs (hips 195 mm up, 120 mm links) the wrists sit 86 mm ahead of the hips
  // and 17 mm above them, clear of the top of an object in front of the body.
  const std::array<double, 4> q{0.0, 1.4, -2.4, 0.0};
  return {q, q};
}

bool ClampToLimits(const RobotModel& robot, ArmPosture* posture) {
  bool within = true;
  for (int side = 0; side < 2; ++side) {
    const LegModel& leg = robot.legs[side == 0 ? robot.left_hand : robot.right_hand];
    std::array<double, 4>& q = side == 0 ? posture->left : posture->right;
    for (int j = 0; j < 4; ++j) {
      const double limited = std::clamp(q[j], leg.limits[j].lower_rad, leg.limits[j].upper_rad);
      within = within && limited == q[j];
      q[j] = limited;
    }
  }
  return within;
}

std::array<int, 4> LegsInProtocolOrder(const RobotModel& robot) {
  const char* order[4] = {"fl", "fr", "hl", "hr"};
  std::array<int, 4> index{-1, -1, -1, -1};
  for (int k = 0; k < 4; ++k) {
    for (int i = 0; i < static_cast<int>(robot.legs.size()); ++i) {
      if (robot.legs[i].name == order[k]) index[k] = i;
    }
  }
  return index;
}

Eigen::Isometry3d ForwardKinematics(const LegModel& leg, const std::array<double, 4>& q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const ChainJoint& joint : leg.chain) {
    X = X * joint.origin;
    if (joint.fixed) continue;
    X = X * Eigen::AngleAxisd(JointAngle(joint, q), joint.axis.normalized());
  }
  return X;
}

std::vector<Eigen::Vector3d> LegPoints(const LegModel& leg, const std::array<double, 4>& q) {
  std::vector<Eigen::Vector3d> points;
  const auto add = [&](const Eigen::Vector3d& p) {
    if (points.empty() || (points.back() - p).norm() > 1e-9) points.push_back(p);
  };
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (const ChainJoint& joint : leg.chain) {
    X = X * joint.origin;
    if (joint.fixed) continue;
    add(X.translation());
    X = X * Eigen::AngleAxisd(JointAngle(joint, q), joint.axis.normalized());
  }
  add(X.translation());
  return points;
}

SensorMount SensorMountOf(const RobotModel& robot) {
  SensorMount mount;
  mount.forward_m = robot.X_BC.translation().x();
  mount.height_m = robot.X_BC.translation().z();
  const Eigen::Vector3d axis = robot.X_BC.linear().col(2);  // the optical axis in B
  mount.pitch_rad = std::atan2(-axis.z(), axis.head<2>().norm());
  return mount;
}

}  // namespace planegrip::kinematics
