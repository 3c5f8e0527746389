#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::sim {

SimRobot::SimRobot(const Scene& scene, const kinematics::RobotModel& model,
                   const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
                   const SlipConfig& slip, const PhysicsConfig& physics)
    : object_(scene.object),
      model_(model),
      physics_(physics),
      sensor_(camera, noise),
      base_(scene.robot_start, slip, scene.seed * 2654435761u + 1u),
      solids_{ObjectSolid(scene.object)},
      rng_(scene.seed) {}

sensor::DepthImage SimRobot::Observe() {
  observed_from_.push_back(base_.truth());
  return sensor_.Render(solids_, kinematics::CameraPoseInWorld(model_, base_.truth()), &rng_);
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
