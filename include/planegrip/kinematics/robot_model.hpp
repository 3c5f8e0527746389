#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"

namespace planegrip::kinematics {

/// A box of a link's collision geometry: its size and its frame in the link's frame.
struct LinkBox {
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
};

/// One joint of a leg's chain from the base to its tip, as the URDF gives it.
struct ChainJoint {
  std::string name;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< parent to joint frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< in the joint frame
  bool fixed = true;
  int actuated = -1;  ///< index 0..3 of an actuated joint, -1 otherwise
  int mimic = -1;     ///< for a mimic joint: the actuated index it follows
  double multiplier = 1.0;
  double offset = 0.0;
  std::vector<LinkBox> child_boxes;  ///< the child link's collision boxes, in its frame
};

struct JointLimits {
  double lower_rad = -M_PI;
  double upper_rad = M_PI;
  bool Contains(double q) const { return q >= lower_rad - 1e-9 && q <= upper_rad + 1e-9; }
};

/// A 4-DOF leg: hip yaw, shoulder pitch, elbow pitch, wrist yaw, with the wrist kept level by
/// a parallelogram (mimic joints). Joint angles q = (yaw, shoulder, elbow, wrist) in radians:
/// pitch angles lift the link above horizontal, wrist yaw turns the hand left of the leg's
/// heading.
struct LegModel {
  std::string name;  ///< "fl", "fr", "hl", "hr"
  bool has_hand = false;
  std::string tip_link;
  Eigen::Vector3d p_BH = Eigen::Vector3d::Zero();  ///< the hip (yaw axis at shoulder height)
  double upper_arm_m = 0.0;                        ///< L1, shoulder to elbow
  double forearm_m = 0.0;                          ///< L2, elbow to wrist
  double hand_m = 0.0;                             ///< L3, wrist to the tip, level
  std::array<JointLimits, 4> limits;
  std::array<std::string, 4> joint_names;
  std::vector<ChainJoint> chain;  ///< base_link to the tip, for the forward kinematics
};

/// The robot: its body, legs, and the depth sensor's frame.
struct RobotModel {
  std::string name;
  Eigen::Vector3d body_size_m = Eigen::Vector3d::Zero();    ///< length (x), width (y), height
  Eigen::Vector3d body_centre_B = Eigen::Vector3d::Zero();  ///< the body box's centre in B
  std::vector<LegModel> legs;
  int left_hand = -1;   ///< index in legs of the hand on the +Y side
  int right_hand = -1;  ///< and on the -Y side
  /// X_BC: the camera frame C (X right, Y down, Z along the optical axis) in B.
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
};

/// The angle of one joint of a chain for actuated joint angles q: its own, a mimic's source
/// times the multiplier plus the offset, or 0 for a fixed joint.
inline double JointAngle(const ChainJoint& joint, const std::array<double, 4>& q) {
  if (joint.actuated >= 0) return q[joint.actuated];
  if (joint.mimic >= 0) return joint.multiplier * q[joint.mimic] + joint.offset;
  return 0.0;
}

/// Joint angles or targets (hip yaw, shoulder, elbow, wrist), radians, for the two hands.
struct ArmPosture {
  std::array<double, 4> left{};
  std::array<double, 4> right{};
};

/// The safe posture the arms drive with and return to after any failure: folded and raised,
/// hands above the hips.
ArmPosture StowedPosture();

/// Clamps both hands' joint angles to their URDF limits; false when any had to be.
bool ClampToLimits(const RobotModel& robot, ArmPosture* posture);

/// The legs' indices in robot.legs in the order front-left, front-right, hind-left,
/// hind-right (the serial protocol's joint order, docs/protocol.md), by their names "fl",
/// "fr", "hl", "hr"; -1 for a leg the model does not have.
std::array<int, 4> LegsInProtocolOrder(const RobotModel& robot);

/// X_BT: the tip frame of `leg` in B for actuated joint angles q, through every joint of its
/// chain (mimic joints follow their source). Independent of the closed-form model.
Eigen::Isometry3d ForwardKinematics(const LegModel& leg, const std::array<double, 4>& q);

/// The leg's points in B for joint angles q: the origin of each revolute joint in chain order
/// (coincident ones once) and the tip. For planegrip's legs: hip, elbow, wrist, tip.
std::vector<Eigen::Vector3d> LegPoints(const LegModel& leg, const std::array<double, 4>& q);

/// The sensor mounting the observation planner needs, from X_BC: forward offset, height and
/// downward pitch of the optical axis.
struct SensorMount {
  double forward_m = 0.0;
  double height_m = 0.0;
  double pitch_rad = 0.0;
};
SensorMount SensorMountOf(const RobotModel& robot);

/// The body's rectangle on the floor for the robot at X_WB, counter-clockwise, in W.
inline std::vector<Eigen::Vector2d> BodyOutline(const RobotModel& robot, const Pose2& X_WB) {
  const double hx = 0.5 * robot.body_size_m.x(), hy = 0.5 * robot.body_size_m.y();
  return {X_WB * Eigen::Vector2d(hx, hy), X_WB * Eigen::Vector2d(-hx, hy),
          X_WB * Eigen::Vector2d(-hx, -hy), X_WB * Eigen::Vector2d(hx, -hy)};
}

/// X_WC = X_WB X_BC: the camera frame in W for the robot standing at X_WB.
inline Eigen::Isometry3d CameraPoseInWorld(const RobotModel& robot, const Pose2& X_WB) {
  return ToIsometry3(X_WB) * robot.X_BC;
}

}  // namespace planegrip::kinematics
