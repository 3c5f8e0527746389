#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/robot/robot.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::sim {

/// Settings of the grip physics (MuJoCo) and of its judge. SI units.
struct PhysicsConfig {
  double timestep_s = 0.001;
  /// The simulated motor controller's cycle: Cycle() advances the physics this long, with
  /// the joint targets and the base velocity held.
  double control_period_s = 0.01;
  /// The joint servos: torque = stiffness (target - angle), limited; damping on each joint.
  double servo_stiffness_nm_per_rad = 40.0;
  double servo_damping_nms_per_rad = 1.0;
  double servo_torque_limit_nm = 20.0;  ///< the URDF's effort limit
  double link_mass_kg = 0.08;           ///< each arm link that has a collision box
  /// The judge's "held" (for reports and tests; the mission never reads it): from the start of
  /// the carry (the base's first motion with the object lifted) on, the object is this far
  /// clear of the floor, touches both hands, lies between them (its centre of mass projects
  /// between the tips), and moves less than slip_m in them (from where it sat when the carry
  /// began), and stands upright within max_tilt_rad (its vertical axis from W's: an object
  /// pitched in the hands, one edge low, is not held even while it clears the floor).
  double clearance_m = 0.03;
  double slip_m = 0.03;
  double max_tilt_rad = 10.0 * M_PI / 180.0;
  double contact_loss_s = 0.05;    ///< a hand off the object longer than this has let go
  double trace_interval_s = 0.02;  ///< how often the trace samples the run
};

/// Throws InputError naming the setting when one is out of range.
void ValidateConfig(const PhysicsConfig& config);

/// One sample of a physics run, for plots and checks.
struct PhysicsSample {
  double t_s = 0.0;
  Eigen::Vector3d object_W = Eigen::Vector3d::Zero();  ///< the object's centre of mass
  Eigen::Vector3d tip_left_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_right_W = Eigen::Vector3d::Zero();
  double clearance_m = 0.0;  ///< the object's lowest point above the floor
  double off_hands_m = 0.0;  ///< its centre's distance from the line between the tips
  double force_left_n = 0.0, force_right_n = 0.0;  ///< normal force on each hand's face
};

/// Why the judge says the object was not held over the carry; kNone when it was.
enum class HeldFailure {
  kNotCarried,  ///< the carry never began
  kNotLifted,   ///< when it began, the object was not clear, touching both hands and between
  kCameDown,    ///< in the carry its lowest point came below clearance_m
  kOutOfHands,  ///< its centre of mass left the space between the tips
  kLostTouch,   ///< a hand was off it for longer than contact_loss_s
  kSlid,        ///< it moved more than slip_m in the hands
  kTilted,      ///< it leaned more than max_tilt_rad from upright
  kUnstable,    ///< the physics became unstable
  kNone,        ///< held from the start of the carry on
};
std::string to_string(HeldFailure failure);

/// What really happened, as the judge saw it.
struct PhysicsResult {
  HeldFailure held = HeldFailure::kNotCarried;  ///< the judge's verdict
  bool lifted = false;  ///< the object was clear of the floor by clearance_m between the hands
  bool carry_started = false;  ///< the base moved with the arms out
  bool carried = false;        ///< lifted when the carry began, and held from then on
  std::string failure;         ///< why not carried, empty when carried
  double failure_time_s = 0.0;
  double clearance_after_lift_m = 0.0;  ///< at the start of the carry (or the highest, if none)
  double min_clearance_carry_m = 0.0;
  double max_off_hands_m = 0.0;       ///< the centre of mass from the line between the tips
  double max_slip_m = 0.0;            ///< how far the object moved in the hands over the carry
  double max_tilt_rad = 0.0;          ///< how far it leaned from upright over the carry
  double carried_m = 0.0;             ///< how far the base moved in the physics
  double squeeze_force_left_n = 0.0;  ///< the hands' normal forces when the carry began
  double squeeze_force_right_n = 0.0;
  double sim_time_s = 0.0;
  std::vector<PhysicsSample> trace;
};

/// One physics step as the judge sees it.
struct HeldObservation {
  double t_s = 0.0;
  double clearance_m = 0.0;  ///< the object's lowest point above the floor
  /// Where the object's centre of mass projects on the segment between the tips: 0 at the
  /// left tip, 1 at the right; between the hands means strictly inside (0, 1).
  double along = 0.5;
  double off_hands_m = 0.0;  ///< its distance from that segment
  double tilt_rad = 0.0;     ///< the angle of its vertical axis from W's
  /// The centre of mass relative to the tips' midpoint (W): its change is the slip.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::array<double, 2> force_n{0.0, 0.0};  ///< the normal force on the left and right hand
  bool base_moving = false;                 ///< the base has a velocity command
};

/// The judge of "held" (PhysicsConfig): fed one observation per physics step, it gives the
/// verdict in a PhysicsResult. The carry begins at the first step with the base moving: then
/// the object must be clear, touching both hands and between them, and from then on stay so
/// and move less than slip_m in the hands. The first failure is the verdict.
class HeldJudge {
 public:
  HeldJudge(const PhysicsConfig& config, PhysicsResult* result);
  void Observe(const HeldObservation& o);
  /// The physics became unstable at t_s: not held.
  void Unstable(double t_s);
  /// Words the verdict of a run whose carry never began (call before reading the result).
  void Finish() const;

 private:
  void Fail(HeldFailure failure, double t_s, const std::string& why);
  PhysicsConfig config_;
  PhysicsResult* result_;
  std::array<long, 2> untouched_steps_{0, 0};  // each hand's steps without force
  Eigen::Vector3d grip_offset_ = Eigen::Vector3d::Zero();
};

/// The arms, the base and the object in MuJoCo, stepped by a controller: the floor; the
/// object a free body with its mass and friction (the object's friction governs its
/// contacts); the robot's body moved with its commanded velocity (a kinematic base, its
/// position and velocity set at every step; the tracked base's slip is modelled by
/// TrackedBase, before the grip); the two hand legs built from the URDF's chains, their
/// actuated joints position servos, the parallelogram (mimic) joints equality constraints,
/// the links their collision boxes. The servos are gravity-compensated for the arms' own
/// weight, as a real controller would be. A judge watches every step (PhysicsResult).
class GripPhysics {
 public:
  /// X_WB: where the robot truly stands; the arms start at rest in `arms`. Throws InputError
  /// for a bad model or config.
  GripPhysics(const ObjectSpec& object, const kinematics::RobotModel& robot, const Pose2& X_WB,
              const kinematics::ArmPosture& arms, const PhysicsConfig& config);
  ~GripPhysics();
  GripPhysics(const GripPhysics&) = delete;
  GripPhysics& operator=(const GripPhysics&) = delete;

  /// The servos' targets, held until the next call.
  void SetArmTargets(const kinematics::ArmPosture& targets);
  /// The base's velocity, forward (m/s) and turn rate (rad/s), held until the next call.
  void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s);
  /// Steps the physics for `duration_s` (whole timesteps). Nothing moves once it is unstable.
  void Advance(double duration_s);

  /// The hand joints' angles and the servos' torques.
  robot::ArmState ReadArms() const;
  /// Where the base truly is.
  Pose2 BasePose() const;
  bool unstable() const { return unstable_; }
  /// The judge's verdict so far.
  const PhysicsResult& result() const;

  /// The MJCF the model was built from.
  const std::string& mjcf() const { return mjcf_; }

 private:
  void Judge();

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string mjcf_;
  mutable PhysicsResult result_;  // result() words the verdict of a run that never carried
  std::unique_ptr<HeldJudge> judge_;
  bool unstable_ = false;
};

/// The MJCF text of the scene above, the robot at the world's origin until Run() places it
/// (exposed for tests and for looking at it in MuJoCo's viewer).
std::string BuildGripMjcf(const ObjectSpec& object, const kinematics::RobotModel& robot,
                          const PhysicsConfig& config);

}  // namespace planegrip::sim
