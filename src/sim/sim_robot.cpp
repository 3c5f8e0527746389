#include "planegrip/sim/sim_robot.hpp"

#include <algorithm>
#include <cmath>

namespace planegrip::sim {

std::vector<ConvexSolid> RobotSolids(const kinematics::RobotModel& model, const Pose2& X_WB,
                                     const kinematics::ArmPosture& arms, int first_id) {
  std::vector<ConvexSolid> solids;
  const Eigen::Isometry3d X_W = ToIsometry3(X_WB);
  const kinematics::ArmPosture stowed = kinematics::StowedPosture();
  for (int i = 0; i < static_cast<int>(model.legs.size()); ++i) {
    const kinematics::LegModel& leg = model.legs[i];
    const std::array<double, 4>& q = i == model.left_hand    ? arms.left
                                     : i == model.right_hand ? arms.right
                                                             : stowed.left;
    Eigen::Isometry3d X = X_W;
    for (const kinematics::ChainJoint& joint : leg.chain) {
      X = X * joint.origin;
      if (!joint.fixed)
        X = X * Eigen::AngleAxisd(kinematics::JointAngle(joint, q), joint.axis.normalized());
      for (const kinematics::LinkBox& box : joint.child_boxes) {
        solids.push_back(
            BoxSolid(X * box.origin, box.size_m, first_id + static_cast<int>(solids.size())));
      }
    }
  }
  return solids;
}

SimRobot::SimRobot(const Scene& scene, const kinematics::RobotModel& model,
                   const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
                   const SlipConfig& slip, const PhysicsConfig& physics)
    : object_(scene.object),
      model_(model),
      physics_config_(physics),
      sensor_(camera, noise),
      base_(scene.robot_start, slip, scene.seed * 2654435761u + 1u),
      base_before_move_(base_),
      truth_after_move_(scene.robot_start),
      solids_{ObjectSolid(scene.object)},
      rng_(scene.seed),
      arms_(kinematics::StowedPosture()) {
  ValidateConfig(physics);
}

SimRobot::~SimRobot() = default;

sensor::DepthImage SimRobot::Observe() { return RenderView(PrepareView()); }

SimRobot::View SimRobot::PrepareView() {
  const Pose2 X_WB = truth();
  observed_from_.push_back(X_WB);
  // The object and the robot's own legs, which the camera sees where they come into its view.
  View view;
  view.solids = solids_;
  for (ConvexSolid& part : RobotSolids(model_, X_WB, arms_)) view.solids.push_back(std::move(part));
  view.X_WC = kinematics::CameraPoseInWorld(model_, X_WB);
  return view;
}

sensor::DepthImage SimRobot::RenderView(const View& view) {
  return sensor_.Render(view.solids, view.X_WC, &rng_);
}

Pose2 SimRobot::MoveTo(const Pose2& target) {
  if (stopped_) return base_.believed();
  EndPhysics();
  base_before_move_ = base_;
  base_.MoveTo(target);
  truth_after_move_ = base_.truth();
  return base_.believed();
}

Pose2 SimRobot::CutLastMoveShort(const Pose2& reached) {
  base_ = base_before_move_;
  base_.MoveTo(reached);
  truth_after_move_ = base_.truth();
  return base_.believed();
}

Pose2 SimRobot::Odometry() const { return base_.believed(); }

void SimRobot::SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) {
  if (stopped_) return;
  forward_m_s_ = forward_m_s;
  yaw_rate_rad_s_ = yaw_rate_rad_s;
  if (physics_) physics_->SetBaseVelocity(forward_m_s, yaw_rate_rad_s);
}

bool SimRobot::SetArmTargets(const kinematics::ArmPosture& targets) {
  if (stopped_) return false;
  kinematics::ArmPosture clamped = targets;
  const bool within = kinematics::ClampToLimits(model_, &clamped);
  if (!physics_) {
    physics_ =
        std::make_unique<GripPhysics>(object_, model_, base_.truth(), arms_, physics_config_);
    physics_->SetBaseVelocity(forward_m_s_, yaw_rate_rad_s_);
  }
  arms_ = clamped;
  physics_->SetArmTargets(clamped);
  return within;
}

robot::ArmState SimRobot::ReadArms() const {
  if (physics_) return physics_->ReadArms();
  robot::ArmState state;  // at rest where the servos hold them, bearing nothing
  state.position_rad = arms_;
  return state;
}

bool SimRobot::Cycle() {
  if (stopped_) return false;
  const double dt = physics_config_.control_period_s;
  // Odometry integrates the commanded velocity.
  const Pose2 believed = base_.believed();
  const Eigen::Vector2d heading(std::cos(believed.yaw_rad), std::sin(believed.yaw_rad));
  const Pose2 next{believed.position_m + forward_m_s_ * dt * heading,
                   believed.yaw_rad + yaw_rate_rad_s_ * dt};
  if (physics_) {
    physics_->Advance(dt);
    base_.Place(next, physics_->BasePose());
  } else {
    const Pose2 X = base_.truth();
    const Eigen::Vector2d h(std::cos(X.yaw_rad), std::sin(X.yaw_rad));
    base_.Place(next, {X.position_m + forward_m_s_ * dt * h, X.yaw_rad + yaw_rate_rad_s_ * dt});
  }
  return true;
}

void SimRobot::EmergencyStop() {
  SetBaseVelocity(0.0, 0.0);
  if (physics_) SetArmTargets(physics_->ReadArms().position_rad);
  stopped_ = true;
}

const PhysicsResult& SimRobot::physics() const {
  return physics_ ? physics_->result() : physics_result_;
}

Pose2 SimRobot::truth() const { return base_.truth(); }

void SimRobot::EndPhysics() {
  if (!physics_) return;
  physics_result_ = physics_->result();
  physics_.reset();
}

}  // namespace planegrip::sim
