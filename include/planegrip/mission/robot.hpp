#pragma once

#include "planegrip/core/pose.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::mission {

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
};

}  // namespace planegrip::mission
