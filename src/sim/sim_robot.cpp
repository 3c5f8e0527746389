#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::sim {

std::vector<ConvexSolid> RobotSolids(const kinematics::RobotModel& model, const Pose2& X_WB,
                                     const planning::ArmPosture& arms, int first_id) {
  std::vector<ConvexSolid> solids;
  const Eigen::Isometry3d X_W = ToIsometry3(X_WB);
  const planning::ArmPosture stowed = planning::StowedPosture();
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
      physics_(physics),
      sensor_(camera, noise),
      base_(scene.robot_start, slip, scene.seed * 2654435761u + 1u),
      solids_{ObjectSolid(scene.object)},
      rng_(scene.seed),
      arms_(planning::StowedPosture()) {}

sensor::DepthImage SimRobot::Observe() {
  observed_from_.push_back(base_.truth());
  // The object and the robot's own legs, which the camera sees where they come into its view.
  std::vector<ConvexSolid> solids = solids_;
  for (ConvexSolid& part : RobotSolids(model_, base_.truth(), arms_))
    solids.push_back(std::move(part));
  return sensor_.Render(solids, kinematics::CameraPoseInWorld(model_, base_.truth()), &rng_);
}

Pose2 SimRobot::MoveTo(const Pose2& target) {
  base_.MoveTo(target);
  return base_.believed();
}

mission::ManipulationResult SimRobot::GripLiftCarry(const planning::GripMotion& motion) {
  GripPhysics physics(object_, model_, base_.truth(), physics_);
  physics_result_ = physics.Run(motion);
  arms_stowed_ = physics_result_.arms_stowed;
  mission::ManipulationResult result;
  result.lifted = physics_result_.lifted;
  result.carried = physics_result_.carried;
  result.failure = physics_result_.failure;
  result.failed_phase = physics_result_.failed_phase;
  result.lift_clearance_m = physics_result_.clearance_after_lift_m;
  result.squeeze_force_left_n = physics_result_.squeeze_force_left_n;
  result.squeeze_force_right_n = physics_result_.squeeze_force_right_n;
  return result;
}

void SimRobot::StowArms() {
  // Before a grip the arms never left the stowed posture; after a failed one the physics
  // run has already stowed them, or says it could not.
  if (physics_result_.trace.empty()) arms_stowed_ = true;
}

}  // namespace planegrip::sim
