#pragma once

#include <Eigen/Core>
#include <array>
#include <string>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/planning/grip_motion.hpp"
#include "planegrip/robot/robot.hpp"

namespace planegrip::mission {

// The robot the mission drives (planegrip/robot/robot.hpp), by its short names here.
using robot::ArmState;
using robot::Robot;
using robot::RobotStop;

/// Settings of the grip, lift and carry controller. SI units.
struct GripControllerConfig {
  double posture_time_s = 1.0;   ///< each change of posture takes this long
  double hold_time_s = 0.5;      ///< and is held this long before the next
  double carry_speed_m_s = 0.3;  ///< the base's top speed while carrying
  /// The friction coefficient between the hands and an object that the controller counts on
  /// (a belief, not the object's truth): a hand whose sensed force along its face exceeds
  /// this times its push is at the limit of friction, and the object is slipping.
  double friction_coefficient = 0.5;
  /// After the lift the hands together must bear at least this much weight (N): less, and
  /// they hold nothing.
  double min_lift_load_n = 0.5;
  /// After the lift each hand must bear less than friction_coefficient / lift_friction_margin
  /// times its push. Nearer the limit its pad may have slid up the face while the object
  /// stayed on the floor (sliding, friction holds the sensed load at the limit, and the joints
  /// cannot tell a slide from a lift: a 3 kg box gripped for 0.4 kg bore 96 % of the limit and
  /// was dragged along the floor), so the lift is not proven: not_lifted. Above 1.
  double lift_friction_margin = 1.2;
  /// After the lift each hand's tip, where its joints' measured angles put it, must have
  /// risen at least this fraction of the planned lift above where it was at the squeeze: a
  /// heavy object holds the servos down (each sags by its torque over its stiffness), and an
  /// object the hands barely raise is not off the floor.
  double min_rise_fraction = 0.5;
  /// A joint whose measured effort reaches this fraction of its limit (the URDF's effort,
  /// `effort_limit_nm`) while the hands fail to rise is a joint the weight holds down: the
  /// object is too heavy for the arms, not merely not lifted.
  double effort_limit_nm = 20.0;
  double saturated_fraction = 0.9;
  /// The safety factor on friction the squeeze is sized with (the grip planner's): after the
  /// lift each hand must push at least friction_safety * (its half of the weight the hands
  /// measured) / friction_coefficient.
  double friction_safety = 1.5;
  /// A hand at the limit of friction (after the lift, or slipping in the carry) makes the
  /// controller squeeze harder by this factor, up to max_resqueezes times in all, while the
  /// predicted efforts stay under saturated_fraction of the limit; then the object is set
  /// down (object_slipped, or too_heavy when the measured weight needs more than the arms
  /// can give).
  double resqueeze_factor = 1.5;
  int max_resqueezes = 2;
  /// A hand whose push falls below this fraction of the planned squeeze has let go.
  double lost_push_fraction = 0.3;
  /// The hands' load falling below this fraction of the load after the lift: dropped. (The
  /// load sensed from the efforts follows the weight within some 50 % on a prism, whose faces
  /// the pads meet near their edges: a drop shows as a load near zero.)
  double drop_fraction = 0.25;
  /// Closing, a hand feels its face when its sensed push rises by the motion's
  /// contact_force_n over the median push of this stretch of time before (a freely moving
  /// hand pushes on its own damping, which drifts slowly) ...
  double contact_window_s = 0.05;
  /// ... in this many control cycles in a row (a cycle late or lost on the link is a spike).
  int contact_cycles = 3;
  /// How long a sensed fault must last to count (contacts flicker from cycle to cycle).
  double fault_time_s = 0.05;
  /// A joint within this of its stowed angle counts as stowed.
  double stowed_tolerance_rad = 0.05;
};

/// Throws InputError naming the setting when one is out of range.
void ValidateConfig(const GripControllerConfig& config);

/// Why a grip, lift and carry ended; the default is a failure.
enum class GripFailure {
  kStopped,          ///< the robot stopped (emergency stop, or its controller out of reach)
  kNoFace,           ///< closing, a hand felt no face within reach_past_m past the map's face
  kCloseLimit,       ///< closing, a hand met its joint limits before its face
  kLiftUnreachable,  ///< a hand cannot rise from where it met its face
  kNotLifted,        ///< after the lift the hands bear no weight, did not rise, or slip
  kTooHeavy,         ///< the hands did not rise, their joints at their effort limits
  kLostContact,      ///< a hand stopped feeling its face while holding
  kSlipping,         ///< while carrying, a hand's friction reached its limit
  kDropped,          ///< while carrying, the hands' load fell
  kNone,             ///< gripped, lifted and carried
};
std::string to_string(GripFailure failure);

/// What a grip, lift and carry did, as the robot's joints sensed it.
struct GripOutcome {
  GripFailure failure = GripFailure::kStopped;
  std::string phase;         ///< the phase it ended in ("close", "lift", "carry", ...)
  std::string message;       ///< why, for a person; empty on success
  bool lifted = false;       ///< the hands bore the object's weight after the lift
  bool carried = false;      ///< and kept it over the carry
  bool arms_stowed = false;  ///< the arms ended stowed (after a failure)
  /// How far past (negative: short of) its expected face each hand met its face, left, right.
  std::array<double, 2> contact_travel_m{0.0, 0.0};
  std::array<double, 2> squeeze_force_n{0.0, 0.0};  ///< each hand's sensed push, held
  double lift_load_n = 0.0;  ///< the weight both hands bear after the lift (sensed)
  /// The object's mass the hands measured after the lift, lift_load_n / g (kg); 0 before.
  double measured_mass_kg = 0.0;
  /// How far each hand's tip rose in the lift, from its joints' measured angles (m).
  std::array<double, 2> lift_rise_m{0.0, 0.0};
  /// Why the lift was judged good (or not), for a person: the rises, the load, the friction.
  std::string lift_judgement;
  /// The push each hand was commanded at the end (N): the planned squeeze, raised for the
  /// measured weight or a slip; and how many times it was raised.
  double commanded_squeeze_n = 0.0;
  int resqueezes = 0;
  double duration_s = 0.0;  ///< control time from start to end
  int cycles = 0;           ///< control cycles run
};

/// The force (N, in B) that a tip at joint angles q applies, from its four joints' efforts
/// (N m): the least-squares F of effort = J^T F, with J the tip's position Jacobian.
Eigen::Vector3d SensedTipForce(const kinematics::LegModel& leg, const std::array<double, 4>& q,
                               const std::array<double, 4>& effort_nm);

/// The grip, lift and carry of a planned GripMotion, run on a Robot at its control rate:
/// stowed, turned, above, open; a guarded close of each hand along its push until it feels
/// its face (from the joint efforts); the squeeze; the lift (the tips up from where they met
/// their faces); a forward carry with a minimum-jerk profile. While holding it watches each
/// hand's push and friction and the hands' load. On a failure it lets go and stows the arms.
class GripController {
 public:
  GripController(Robot* robot, const kinematics::RobotModel& model,
                 const GripControllerConfig& config);

  GripOutcome Run(const planning::GripMotion& motion);

  /// Drives the arms from where they are to the stowed posture and holds it; true when they
  /// ended there.
  bool Stow();

  /// Whether the arms' measured angles are all within stowed_tolerance_rad of the stowed ones.
  bool ArmsStowed() const;

 private:
  Robot* robot_;
  kinematics::RobotModel model_;
  GripControllerConfig config_;
};

}  // namespace planegrip::mission
