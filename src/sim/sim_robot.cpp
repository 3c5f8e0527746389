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
  const Pose2& X_WB = base_.truth();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(X_WB.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() << X_WB.position_m, 0.0;
  observed_from_.push_back(X_WB);
  return sensor_.Render(solids_, X * model_.X_BC, &rng_);
}

Pose2 SimRobot::MoveTo(const Pose2& target) {
  base_.MoveTo(target);
  return base_.believed();
}

}  // namespace planegrip::sim
