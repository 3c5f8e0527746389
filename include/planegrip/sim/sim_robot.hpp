#pragma once

#include <memory>
#include <random>
#include <vector>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/robot/robot.hpp"
#include "planegrip/sim/depth_sensor.hpp"
#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/tracked_base.hpp"

namespace planegrip::sim {

/// The robot's own parts as the depth sensor sees them: every collision box of every leg,
/// for the hand legs at `arms` and the hind legs stowed, on the robot standing at X_WB. Not
/// the body, which holds the camera (it looks out of the body's front).
std::vector<ConvexSolid> RobotSolids(const kinematics::RobotModel& model, const Pose2& X_WB,
                                     const kinematics::ArmPosture& arms, int first_id = 10);

/// The robot in simulation: a tracked base that slips, a time-of-flight camera on its
/// URDF mount, the scene's object on the floor, and, from the first joint target on, the
/// arms, the base and the object in MuJoCo from where the base truly stands (a move ends
/// that physics). It keeps the true poses and the physics judge's verdict, for reports and
/// tests; the mission sees only what the Robot interface reports.
class SimRobot : public robot::Robot {
 public:
  SimRobot(const Scene& scene, const kinematics::RobotModel& model,
           const sensor::PinholeCamera& camera, const TofNoiseConfig& noise, const SlipConfig& slip,
           const PhysicsConfig& physics = {});
  ~SimRobot() override;

  sensor::DepthImage Observe() override;
  /// Observe() in two halves, for a camera that runs beside the controller: what the
  /// camera sees from where the robot truly is (recorded as a view), then the rendering,
  /// which touches only the camera's own state.
  struct View {
    std::vector<ConvexSolid> solids;
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  };
  View PrepareView();
  sensor::DepthImage RenderView(const View& view);
  Pose2 MoveTo(const Pose2& target) override;
  /// The last MoveTo cut short (a stop, or a newer move, while a real base would still be on
  /// its way): the base as it was before it, moved to `reached` instead (a pose in the
  /// believed world on the way to that move's target), with the shorter move's slip. Done
  /// after an emergency stop too: it says where the base stopped.
  Pose2 CutLastMoveShort(const Pose2& reached);
  Pose2 Odometry() const override;
  void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) override;
  bool SetArmTargets(const kinematics::ArmPosture& targets) override;
  robot::ArmState ReadArms() const override;
  double ControlPeriod() const override { return physics_config_.control_period_s; }
  bool Cycle() override;
  void EmergencyStop() override;
  robot::RobotStop StopReason() const override {
    return stopped_ ? robot::RobotStop::kEmergencyStop : robot::RobotStop::kNone;
  }

  /// The judge's verdict on the physics so far (the last one, after a move; empty before).
  const PhysicsResult& physics() const;

  /// Where the robot truly is.
  Pose2 truth() const;
  /// Where it truly was when its last move ended (at the grip pose, before the carry).
  const Pose2& truth_after_move() const { return truth_after_move_; }
  /// The true pose at each Observe().
  const std::vector<Pose2>& observed_from() const { return observed_from_; }
  bool emergency_stopped() const { return stopped_; }

 private:
  void EndPhysics();

  ObjectSpec object_;
  kinematics::RobotModel model_;
  PhysicsConfig physics_config_;
  std::unique_ptr<GripPhysics> physics_;  // from the first joint target to the next move
  PhysicsResult physics_result_;          // the last physics' verdict
  SimulatedDepthSensor sensor_;
  TrackedBase base_;
  TrackedBase base_before_move_;  // as it was before the last MoveTo
  Pose2 truth_after_move_;
  double forward_m_s_ = 0.0, yaw_rate_rad_s_ = 0.0;
  bool stopped_ = false;
  std::vector<ConvexSolid> solids_;
  std::mt19937 rng_;
  kinematics::ArmPosture arms_;  // the joint targets (stowed until the first)
  std::vector<Pose2> observed_from_;
};

}  // namespace planegrip::sim
