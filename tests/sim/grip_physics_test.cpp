#include "planegrip/sim/grip_physics.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/planning/grip_planner.hpp"

namespace planegrip::sim {
namespace {

kinematics::RobotModel Robot() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

// The grip of the object planned from its true side faces, with the robot starting at X_WB.
struct Planned {
  planning::GripPlan plan;
  planning::GripMotion motion;
};
Planned PlanFromTruth(const ObjectSpec& object, const kinematics::RobotModel& robot,
                      const Pose2& X_WB, const planning::GripMotionConfig& motion_config) {
  std::vector<planning::GripFace> faces;
  for (const SceneFace& f : ObjectFaces(object, X_WB)) {
    if (f.name != "top") faces.push_back(ToGripFace(f));
  }
  Planned p;
  planning::GripPlannerConfig grip;
  grip.reach_past_m = 0.04;  // as the mission plans: room to close past the expected face
  p.plan = planning::PlanGrip(faces, ObjectFootprint(object), X_WB, robot, grip);
  EXPECT_EQ(p.plan.status, planning::GripStatus::kOk) << p.plan.message;
  double top = 0.0;
  for (const auto& v : ObjectVerticesInWorld(object)) top = std::max(top, v.z());
  p.motion = planning::PlanGripMotion(p.plan, top, robot, grip, motion_config);
  EXPECT_EQ(p.motion.status, planning::GripMotionStatus::kOk) << p.motion.message;
  return p;
}

TEST(GripPhysics, AHeldBoxStaysHeldOverTheCarry) {
  const kinematics::RobotModel robot = Robot();
  const ObjectSpec box;  // the paper's box, 0.4 kg, friction 0.6
  const Planned p = PlanFromTruth(box, robot, Pose2{}, {});
  GripPhysics physics(box, robot, p.plan.X_WR, {});
  const PhysicsResult r = physics.Run(p.motion);
  EXPECT_TRUE(r.lifted) << r.failure;
  EXPECT_TRUE(r.carried) << r.failure;
  EXPECT_EQ(r.failure, "");
  EXPECT_GE(r.clearance_after_lift_m, 0.03);
  EXPECT_GE(r.min_clearance_carry_m, 0.03);
  EXPECT_LE(r.max_off_hands_m, 0.03);
  EXPECT_NEAR(r.carried_m, 1.0, 1e-6);
  // The servos press with about the force the motion was planned for.
  EXPECT_NEAR(r.squeeze_force_left_n, 15.0, 5.0);
  EXPECT_NEAR(r.squeeze_force_right_n, 15.0, 5.0);
}

TEST(GripPhysics, ABoxSqueezedTooLightlySlipsAndTheArmsAreStowed) {
  const kinematics::RobotModel robot = Robot();
  const ObjectSpec box;
  planning::GripMotionConfig light;
  light.squeeze_force_n = 2.0;  // 2 x 0.6 x 2 N of friction against 3.9 N of weight
  light.contact_force_n = 0.5;
  const Planned p = PlanFromTruth(box, robot, Pose2{}, light);
  GripPhysics physics(box, robot, p.plan.X_WR, {});
  const PhysicsResult r = physics.Run(p.motion);
  EXPECT_FALSE(r.lifted);
  EXPECT_FALSE(r.carried);
  EXPECT_NE(r.failure.find("not lifted"), std::string::npos) << r.failure;
  EXPECT_TRUE(r.arms_stowed);
}

TEST(GripPhysics, APrismIsAMeshStandingOnTheFloorAndIsCarried) {
  const kinematics::RobotModel robot = Robot();
  ObjectSpec prism;
  prism.shape = ObjectShape::kPrism;  // hexagonal, 0.13 m circumradius, 0.15 m high
  prism.X_WO = {{0.56, 0.0}, 0.0};
  const Planned p = PlanFromTruth(prism, robot, Pose2{}, {});
  GripPhysics physics(prism, robot, p.plan.X_WR, {});
  EXPECT_NE(physics.mjcf().find("<mesh name=\"object\""), std::string::npos);
  const PhysicsResult r = physics.Run(p.motion);
  ASSERT_FALSE(r.trace.empty());
  // Settled where the scene put it: on the floor, its centre of mass half its height up.
  EXPECT_NEAR(r.trace.front().clearance_m, 0.0, 0.002);
  EXPECT_NEAR(r.trace.front().object_W.z(), 0.075, 0.002);
  EXPECT_NEAR(r.trace.front().object_W.x(), 0.56, 0.002);
  EXPECT_TRUE(r.carried) << r.failure;
}

TEST(GripPhysics, AHeavierBoxThanTheSqueezeHoldsSlipsDuringTheLift) {
  const kinematics::RobotModel robot = Robot();
  ObjectSpec box;
  box.mass_kg = 3.0;  // 29 N of weight against 2 x 0.6 x 15 N = 18 N of friction
  const Planned p = PlanFromTruth(box, robot, Pose2{}, {});
  GripPhysics physics(box, robot, p.plan.X_WR, {});
  const PhysicsResult r = physics.Run(p.motion);
  EXPECT_FALSE(r.lifted);
  EXPECT_EQ(r.failed_phase, "lift");
  EXPECT_TRUE(r.arms_stowed);
}

TEST(GripPhysics, RejectsBadSettingsByName) {
  const kinematics::RobotModel robot = Robot();
  PhysicsConfig config;
  config.timestep_s = 0.0;
  try {
    GripPhysics physics(ObjectSpec{}, robot, Pose2{}, config);
    FAIL() << "accepted a zero timestep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("timestep_s"), std::string::npos) << e.what();
  }
  config = {};
  config.clearance_m = -1.0;
  EXPECT_THROW(GripPhysics(ObjectSpec{}, robot, Pose2{}, config), InputError);
  planning::GripMotionConfig motion;
  motion.squeeze_force_n = 0.0;
  EXPECT_THROW(planning::ValidateConfig(motion), InputError);
}

}  // namespace
}  // namespace planegrip::sim
