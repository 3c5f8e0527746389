#pragma once

#include <string>

#include "planegrip/core/pose.hpp"
#include "planegrip/planning/grip_motion.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::mission {

/// What a grip, lift and carry did, as the robot senses it.
struct ManipulationResult {
  bool lifted = false;   ///< the object came clear of the floor with the hands
  bool carried = false;  ///< and stayed held over the carry
  std::string failure;   ///< why not, empty on success
  std::string failed_phase;
  double lift_clearance_m = 0.0;  ///< the object's lowest point over the floor after the lift
  double squeeze_force_left_n = 0.0, squeeze_force_right_n = 0.0;  ///< before the lift
};

/// What the mission drives: the simulator or the real robot's controller.
class Robot {
 public:
  virtual ~Robot() = default;
  /// One depth frame from where the robot is.
  virtual sensor::DepthImage Observe() = 0;
  /// Drives the base to `target` (in the believed world frame) and returns where odometry
  /// believes it is.
  virtual Pose2 MoveTo(const Pose2& target) = 0;
  /// Where odometry believes the robot is.
  virtual Pose2 Odometry() const = 0;
  /// From the grip pose: takes the arms through the motion's postures (above, open,
  /// squeeze, lift) and carries. On a failure it lets go and stows the arms itself.
  virtual ManipulationResult GripLiftCarry(const planning::GripMotion& motion) = 0;
  /// Puts the arms in the stowed (safe) posture.
  virtual void StowArms() = 0;
  /// Whether the arms are in the stowed posture.
  virtual bool ArmsStowed() const = 0;
};

}  // namespace planegrip::mission
