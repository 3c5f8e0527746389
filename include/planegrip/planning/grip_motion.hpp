#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/planning/grip_planner.hpp"

namespace planegrip::planning {

using kinematics::ArmPosture;

/// Settings of the grip, lift and carry motion. Lengths in metres, forces in newtons.
/// How far the tips wait outside their faces and how high they lift are the grip planner's
/// (GripPlannerConfig::approach_clearance_m, lift_m): R is chosen so that both are reachable.
struct GripMotionConfig {
  double above_top_m = 0.03;      ///< the tips come down outside the faces from this far
                                  ///< above the object's top
  double squeeze_force_n = 15.0;  ///< each hand's push on its face
  /// The joint servos' stiffness (N m/rad) the squeeze is computed for: a position servo
  /// pushes with this torque per radian of target beyond where the face stops the hand.
  double servo_stiffness_nm_per_rad = 40.0;
  double carry_m = 1.0;  ///< then the robot drives this far forward
  /// The hands close from the open posture along their push direction until each feels its
  /// face (this normal force), up to GripPlannerConfig::reach_past_m past where the face is
  /// expected: the faces of the fused map can be off by the odometry's error at the view
  /// that saw them.
  double contact_force_n = 1.0;
  double close_speed_m_s = 0.04;
};

/// Throws InputError naming the setting when one is out of range.
void ValidateConfig(const GripMotionConfig& config);

enum class GripMotionStatus {
  kOpenUnreachable,  ///< the hands cannot wait outside their faces
  kLiftUnreachable,  ///< the hands cannot rise with the object
  kOk,
};
std::string to_string(GripMotionStatus status);

/// The postures of a grip from the robot standing at the grip pose, in order: stowed;
/// turned (stowed, swung about the hip to the side it will reach); above the open posture; open
/// (tips outside their faces); contact (tips on the face centres, from the grip plan); squeeze
/// (contact plus the servo targets that press each face with the squeeze force); lifted (the
/// squeeze raised by the lift height). Then a forward carry of `carry_m`.
struct GripMotion {
  GripMotionStatus status = GripMotionStatus::kOk;
  std::string message;
  ArmPosture stowed, turned, above, open, contact, squeeze, lifted;
  Eigen::Vector3d tip_left_B = Eigen::Vector3d::Zero();  ///< the contact points, in B
  Eigen::Vector3d tip_right_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_left_B = Eigen::Vector3d::UnitY();  ///< unit, the way each hand pushes
  Eigen::Vector3d push_right_B = Eigen::Vector3d::UnitY();
  /// Each hand's heading in B (rad), held through the close and the lift: along its push for
  /// a parallel pair, along its face's inward normal (the pad flat on it) for one that is not.
  double yaw_left_rad = M_PI / 2, yaw_right_rad = -M_PI / 2;
  GripMotionConfig config;        ///< the squeeze, servos, carry and closing it was made with
  double open_clearance_m = 0.0;  ///< from the grip planner: the open tips are this far back
  double reach_past_m = 0.0;      ///< along the push, may close this far past the face,
  double lift_m = 0.0;            ///< and lift this high
};

/// Plans the motion for a grip plan of status kOk; `object_top_z_m` is the estimated height of
/// the object's top above the floor (the hands come down outside it from above). The squeeze
/// targets are q_contact + K^-1 J^T F: the joint offsets at which servos of stiffness K hold
/// the force F against a face that stops the tip, with J the tip's position Jacobian.
GripMotion PlanGripMotion(const GripPlan& plan, double object_top_z_m,
                          const kinematics::RobotModel& robot, const GripPlannerConfig& grip,
                          const GripMotionConfig& config);

/// Servo targets that press a tip blocked at joint angles q with `force_n` along the unit
/// vector `push` (in B): q + K^-1 J^T F.
std::array<double, 4> SqueezeTargets(const kinematics::LegModel& leg,
                                     const std::array<double, 4>& q, const Eigen::Vector3d& push,
                                     double force_n, double stiffness_nm_per_rad);

/// The branch within limits that puts the tip at p_BT with the hand at azimuth `yaw`,
/// nearest in joint space to `near`; false when none reaches.
bool NearestLegIk(const kinematics::LegModel& leg, const Eigen::Vector3d& p_BT, double yaw,
                  const std::array<double, 4>& near, std::array<double, 4>* q);

/// The 3 x 4 Jacobian of the tip's position in B with respect to the actuated joints, by
/// central differences of the forward kinematics.
Eigen::Matrix<double, 3, 4> TipJacobian(const kinematics::LegModel& leg,
                                        const std::array<double, 4>& q);

}  // namespace planegrip::planning
