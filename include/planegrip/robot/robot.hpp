#pragma once

#include <cmath>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::robot {

/// What the hand legs' joints report: for each hand's four actuated joints (hip yaw,
/// shoulder, elbow, wrist), the measured angle (rad) and the servo's effort (N m, positive
/// along the joint's axis: the torque the servo applies). A tip pushing with force F on
/// something that stops it shows as effort J^T F.
struct ArmState {
  kinematics::ArmPosture position_rad;
  kinematics::ArmPosture effort_nm;
};

/// Why a robot stopped going on (Cycle() false).
enum class RobotStop {
  kNone,
  kEmergencyStop,      ///< an emergency stop (EmergencyStop(), or the operator's)
  kLinkLost,           ///< its controller out of reach: no telemetry within the link's timeout
  kControllerStopped,  ///< its controller stopped itself (its watchdog tripped)
  /// The operator ended the mission (the robot still answers: the arms are stowed). Its
  /// Cycle() returns false once, when the request arrives, then runs again for the stow.
  kAborted,
};

/// A base move on tracks (Robot::MoveTo): turn towards the target, drive to it, turn to its
/// heading. A target behind is reached backing up (a negative distance), not by turning
/// round twice.
struct BaseMove {
  double first_turn_rad = 0.0;
  double distance_m = 0.0;
  double last_turn_rad = 0.0;
};
inline BaseMove PlanBaseMove(const Pose2& from, const Pose2& to) {
  const Eigen::Vector2d d = to.position_m - from.position_m;
  BaseMove move;
  move.distance_m = d.norm();
  double heading = move.distance_m > 1e-6 ? std::atan2(d.y(), d.x()) : from.yaw_rad;
  if (std::abs(WrapAngle(heading - from.yaw_rad)) > M_PI / 2) {
    heading = WrapAngle(heading + M_PI);
    move.distance_m = -move.distance_m;
  }
  move.first_turn_rad = WrapAngle(heading - from.yaw_rad);
  move.last_turn_rad = WrapAngle(to.yaw_rad - heading);
  return move;
}

/// The tracks' speeds in a base move: what the protocol's MOVE asks the controller for
/// (hw::LinkConfig), and the pace at which a console shows a simulated move.
struct BaseSpeeds {
  double forward_m_s = 0.2;
  double turn_rad_s = 0.5;
};
/// How long `move` takes at `speeds` (s).
inline double MoveDuration(const BaseMove& move, const BaseSpeeds& speeds = {}) {
  return (std::abs(move.first_turn_rad) + std::abs(move.last_turn_rad)) / speeds.turn_rad_s +
         std::abs(move.distance_m) / speeds.forward_m_s;
}

/// What the mission drives, at the level a robot's motor controller offers: the simulator
/// (sim::SimRobot) or the real robot over its serial link. Nothing here says what really
/// happened to an object; the mission knows only what these readings tell it.
class Robot {
 public:
  virtual ~Robot() = default;

  // The depth camera.
  /// One depth frame from where the robot is.
  virtual sensor::DepthImage Observe() = 0;

  // The base.
  /// Drives the base to `target` (in the odometry frame: turn, drive, turn) and returns where
  /// odometry believes it is. Only with the arms stowed.
  virtual Pose2 MoveTo(const Pose2& target) = 0;
  /// Where odometry believes the robot is.
  virtual Pose2 Odometry() const = 0;
  /// A velocity command held over the following control cycles: forward (m/s) and turn rate
  /// (rad/s, counter-clockwise).
  virtual void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) = 0;

  // The joints.
  /// Position targets for both hands' joints, held until the next. A target outside the
  /// joint's URDF limits is clamped to them, and the call returns false.
  virtual bool SetArmTargets(const kinematics::ArmPosture& targets) = 0;
  /// The joints' latest measured angles and efforts.
  virtual ArmState ReadArms() const = 0;

  // Time and safety.
  /// The control period (s): Cycle() returns once per period.
  virtual double ControlPeriod() const = 0;
  /// Waits for the next control cycle (the simulator advances by one period; the real robot
  /// waits for its telemetry). False when the robot cannot go on: emergency-stopped, or its
  /// controller is out of reach.
  virtual bool Cycle() = 0;
  /// Stops the base and holds the joints where they are, at once. Cycle() returns false
  /// after it.
  virtual void EmergencyStop() = 0;
  /// Why the robot stopped, kNone while it goes on.
  virtual RobotStop StopReason() const { return RobotStop::kNone; }
  /// What the robot knows of why it stopped (a lost link's reason), empty when nothing.
  virtual std::string StopMessage() const { return ""; }
};

}  // namespace planegrip::robot
