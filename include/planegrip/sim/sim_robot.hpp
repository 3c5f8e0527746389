#pragma once

#include <random>
#include <vector>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/mission/robot.hpp"
#include "planegrip/sim/depth_sensor.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/tracked_base.hpp"

namespace planegrip::sim {

/// The robot in simulation: a tracked base that slips, a time-of-flight camera on its
/// URDF mount, and the scene's object on the floor. Keeps the true poses for the report.
class SimRobot : public mission::Robot {
 public:
  SimRobot(const Scene& scene, const kinematics::RobotModel& model,
           const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
           const SlipConfig& slip);

  sensor::DepthImage Observe() override;
  Pose2 MoveTo(const Pose2& target) override;
  Pose2 Odometry() const override { return base_.believed(); }

  const Pose2& truth() const { return base_.truth(); }
  /// The true pose at each Observe().
  const std::vector<Pose2>& observed_from() const { return observed_from_; }

 private:
  kinematics::RobotModel model_;
  SimulatedDepthSensor sensor_;
  TrackedBase base_;
  std::vector<ConvexSolid> solids_;
  std::mt19937 rng_;
  std::vector<Pose2> observed_from_;
};

}  // namespace planegrip::sim
