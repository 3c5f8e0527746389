#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::sim {

SimRobot::SimRobot(const Scene& scene, const kinematics::RobotModel& model,
                   const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
                   const SlipConfig& slip)
    : model_(model),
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

}  // namespace planegrip::sim
