#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/planning/grip_motion.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::sim {

/// Settings of the grip physics (MuJoCo). SI units.
struct PhysicsConfig {
  double timestep_s = 0.001;
  /// The joint servos: torque = stiffness (target - angle), limited; damping on each joint.
  double servo_stiffness_nm_per_rad = 40.0;
  double servo_damping_nms_per_rad = 1.0;
  double servo_torque_limit_nm = 20.0;  ///< the URDF's effort limit
  double link_mass_kg = 0.08;           ///< each arm link that has a collision box
  double posture_time_s = 1.0;          ///< each change of posture takes this long
  double hold_time_s = 0.5;             ///< and is held this long before the next
  double carry_speed_m_s = 0.3;         ///< the base's top speed while carrying
  /// Gripped: after the lift and all through the carry, the object is this far clear of the
  /// floor, touches both hands, lies between them (its centre of mass projects between the
  /// tips), and moves less than slip_m in them (from where it sat after the lift).
  double clearance_m = 0.03;
  double slip_m = 0.03;
  double contact_loss_s = 0.05;    ///< a hand off the object longer than this has let go
  double trace_interval_s = 0.02;  ///< how often the trace samples the run
};

/// Throws InputError naming the setting when one is out of range.
void ValidateConfig(const PhysicsConfig& config);

/// One sample of a physics run, for plots and checks.
struct PhysicsSample {
  double t_s = 0.0;
  std::string phase;
  Eigen::Vector3d object_W = Eigen::Vector3d::Zero();  ///< the object's centre of mass
  Eigen::Vector3d tip_left_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d tip_right_W = Eigen::Vector3d::Zero();
  double clearance_m = 0.0;  ///< the object's lowest point above the floor
  double off_hands_m = 0.0;  ///< its centre's distance from the line between the tips
  double force_left_n = 0.0, force_right_n = 0.0;  ///< normal force on each hand's face
};

/// What the physics decided.
struct PhysicsResult {
  bool lifted = false;   ///< after the lift, the object clear of the floor by `clearance_m`
  bool carried = false;  ///< and it stayed lifted and between the hands over the carry
  std::string failure;   ///< why not, empty on success
  std::string failed_phase;
  bool arms_stowed = false;  ///< the arms ended in the stowed posture (after a failure)
  double clearance_after_lift_m = 0.0;
  double min_clearance_carry_m = 0.0;
  double max_off_hands_m = 0.0;  ///< the centre of mass from the line between the tips
  double max_slip_m = 0.0;       ///< how far the object moved in the hands over the carry
  double carried_m = 0.0;
  /// How far past its expected face (negative: short of it) each hand met its face.
  std::array<double, 2> contact_travel_m{0.0, 0.0};
  double squeeze_force_left_n = 0.0;  ///< measured at the end of the squeeze
  double squeeze_force_right_n = 0.0;
  double sim_time_s = 0.0;
  std::vector<PhysicsSample> trace;
};

/// The grip, lift and carry in MuJoCo: the floor; the object a free body with its mass and
/// friction (the object's friction governs its contacts); the robot's body moved along its
/// path (a kinematic base, its position and velocity set at every step; the tracked base's
/// slip is modelled by TrackedBase, before the grip); the two
/// hand legs built from the URDF's chains, their actuated joints position servos, the
/// parallelogram (mimic) joints equality constraints, the links their collision boxes. The
/// servos are gravity-compensated for the arms' own weight, as a real controller would be.
class GripPhysics {
 public:
  /// X_WB: where the robot truly stands. Throws InputError for a bad model or config.
  GripPhysics(const ObjectSpec& object, const kinematics::RobotModel& robot, const Pose2& X_WB,
              const PhysicsConfig& config);
  ~GripPhysics();
  GripPhysics(const GripPhysics&) = delete;
  GripPhysics& operator=(const GripPhysics&) = delete;

  /// Runs the motion: stowed, turned, above, open, squeeze, lift, carry. On a failure the hands
  /// open and the arms go back to the stowed posture.
  PhysicsResult Run(const planning::GripMotion& motion);

  /// The MJCF the model was built from.
  const std::string& mjcf() const { return mjcf_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string mjcf_;
};

/// The MJCF text of the scene above, the robot at the world's origin until Run() places it
/// (exposed for tests and for looking at it in MuJoCo's viewer).
std::string BuildGripMjcf(const ObjectSpec& object, const kinematics::RobotModel& robot,
                          const PhysicsConfig& config);

}  // namespace planegrip::sim
