#pragma once

#include <random>
#include <vector>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/mission/robot.hpp"
#include "planegrip/sim/depth_sensor.hpp"
#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/tracked_base.hpp"

namespace planegrip::sim {

/// The robot's own parts as the depth sensor sees them: every collision box of every leg,
/// for the hand legs at `arms` and the hind legs stowed, on the robot standing at X_WB. Not
/// the body, which holds the camera (it looks out of the body's front).
std::vector<ConvexSolid> RobotSolids(const kinematics::RobotModel& model, const Pose2& X_WB,
                                     const planning::ArmPosture& arms, int first_id = 10);

/// The robot in simulation: a tracked base that slips, a time-of-flight camera on its
/// URDF mount, the scene's object on the floor, and the grip, lift and carry in MuJoCo from
/// where the base truly stands. Keeps the true poses and the physics run for the report.
class SimRobot : public mission::Robot {
 public:
  SimRobot(const Scene& scene, const kinematics::RobotModel& model,
           const sensor::PinholeCamera& camera, const TofNoiseConfig& noise, const SlipConfig& slip,
           const PhysicsConfig& physics = {});

  sensor::DepthImage Observe() override;
  Pose2 MoveTo(const Pose2& target) override;
  Pose2 Odometry() const override { return base_.believed(); }
  mission::ManipulationResult GripLiftCarry(const planning::GripMotion& motion) override;
  void StowArms() override;
  bool ArmsStowed() const override { return arms_stowed_; }

  /// The physics run of the last GripLiftCarry (empty before one).
  const PhysicsResult& physics() const { return physics_result_; }

  const Pose2& truth() const { return base_.truth(); }
  /// The true pose at each Observe().
  const std::vector<Pose2>& observed_from() const { return observed_from_; }

 private:
  ObjectSpec object_;
  kinematics::RobotModel model_;
  PhysicsConfig physics_;
  PhysicsResult physics_result_;
  bool arms_stowed_ = true;  // the robot arrives with its arms stowed
  SimulatedDepthSensor sensor_;
  TrackedBase base_;
  std::vector<ConvexSolid> solids_;
  std::mt19937 rng_;
  planning::ArmPosture arms_;  // where the arms are (stowed while observing)
  std::vector<Pose2> observed_from_;
};

}  // namespace planegrip::sim
