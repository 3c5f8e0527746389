#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/io/scene_loader.hpp"

#include <gtest/gtest.h>

#include "planegrip/core/error.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/mission/grip_controller.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/sensor/camera_model.hpp"
#include "planegrip/sim/sim_robot.hpp"
#include "support/load_sag.hpp"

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
                      const Pose2& X_WB, const planning::GripMotionConfig& motion_config,
                      double believed_mass_kg = 0.5) {
  std::vector<planning::GripFace> faces;
  for (const SceneFace& f : ObjectFaces(object, X_WB)) {
    if (f.name != "top") faces.push_back(io::ToGripFace(f));
  }
  Planned p;
  planning::GripPlannerConfig grip;
  grip.reach_past_m = 0.04;  // as the mission plans: room to close past the expected face
  grip.believed_mass_kg = believed_mass_kg;
  p.plan = planning::PlanGrip(faces, ObjectFootprint(object), X_WB, robot, grip);
  EXPECT_EQ(p.plan.status, planning::GripStatus::kOk) << p.plan.message;
  double top = 0.0;
  for (const auto& v : ObjectVerticesInWorld(object)) top = std::max(top, v.z());
  p.motion = planning::PlanGripMotion(p.plan, top, robot, grip, motion_config);
  EXPECT_EQ(p.motion.status, planning::GripMotionStatus::kOk) << p.motion.message;
  return p;
}

// The grip controller on the simulated robot standing exactly at the planned pose: what the
// controller sensed and what the judge saw.
struct Gripped {
  mission::GripOutcome outcome;
  PhysicsResult judged;
  bool stowed = false;
};
Gripped GripAtThePlannedPose(const ObjectSpec& object,
                             const planning::GripMotionConfig& motion_config = {},
                             const PhysicsConfig& physics = {}, double believed_mass_kg = 0.5) {
  const kinematics::RobotModel robot = Robot();
  const Planned p = PlanFromTruth(object, robot, Pose2{}, motion_config, believed_mass_kg);
  Scene scene;
  scene.object = object;
  scene.robot_start = p.plan.X_WR;
  SimRobot sim(scene, robot, sensor::CameraFromFov(224, 171, 1.05, 0.79), {},
               SlipConfig{0, 0, 0, 0}, physics);
  mission::GripController controller(&sim, robot, {});
  Gripped g;
  g.outcome = controller.Run(p.motion);
  g.judged = sim.physics();
  g.stowed = controller.ArmsStowed();
  return g;
}

TEST(GripPhysics, AHeldBoxStaysHeldOverTheCarry) {
  const ObjectSpec box;  // the paper's box, 0.4 kg, friction 0.6
  const Gripped g = GripAtThePlannedPose(box);
  EXPECT_EQ(g.outcome.failure, mission::GripFailure::kNone) << g.outcome.message;
  EXPECT_TRUE(g.outcome.carried);
  const PhysicsResult& r = g.judged;
  EXPECT_TRUE(r.lifted) << r.failure;
  EXPECT_TRUE(r.carried) << r.failure;
  EXPECT_EQ(r.failure, "");
  // The hands rise by the planned lift; the object with them, less what its weight bends the
  // arms' position servos: each hand carries m g / 2, and a tip held by servos of stiffness k
  // gives (J J^T)_zz / k metres per newton vertically (J: the tip's Jacobian). 2.3 mm here,
  // against the 2.6 mm the physics shows: the 1 mm allowed covers what the estimate leaves
  // out (the soft contacts' give, the links' own weight, J taken at the contact posture).
  const kinematics::RobotModel robot = Robot();
  const Planned p = PlanFromTruth(box, robot, Pose2{}, {});
  const double sag = testing::LoadSag(robot, p.motion, box.mass_kg);
  EXPECT_NEAR(r.clearance_after_lift_m, p.motion.lift_m - sag, 0.001);
  EXPECT_NEAR(r.min_clearance_carry_m, r.clearance_after_lift_m, 0.001);  // nothing slid down
  EXPECT_LE(r.max_off_hands_m, 0.03);
  EXPECT_NEAR(r.carried_m, 1.0, 1e-6);
  // The servos press with about the force the motion was planned for, as the contacts
  // measure it and as the joints sense it.
  EXPECT_NEAR(r.squeeze_force_left_n, 15.0, 5.0);
  EXPECT_NEAR(r.squeeze_force_right_n, 15.0, 5.0);
  EXPECT_NEAR(g.outcome.squeeze_force_n[0], 15.0, 3.0);
  EXPECT_NEAR(g.outcome.squeeze_force_n[1], 15.0, 3.0);
  // The hands bear the box's weight: 0.4 kg x 9.81.
  EXPECT_NEAR(g.outcome.lift_load_n, 0.4 * 9.81, 0.8);
}

TEST(GripPhysics, ABoxSqueezedTooLightlySlipsAndTheArmsAreStowed) {
  const ObjectSpec box;
  planning::GripMotionConfig light;
  light.squeeze_force_n = 2.0;  // 2 x 0.6 x 2 N of friction against 3.9 N of weight
  light.contact_force_n = 0.5;
  // Told the box weighs 0.1 kg, the planner asks for no more (1.5 N a hand); told 0.5 kg it
  // would have raised the squeeze to 7.4 N.
  const Gripped g = GripAtThePlannedPose(box, light, {}, 0.1);
  EXPECT_EQ(g.outcome.failure, mission::GripFailure::kNotLifted) << g.outcome.message;
  EXPECT_EQ(g.outcome.phase, "lift");
  EXPECT_FALSE(g.judged.lifted);
  EXPECT_FALSE(g.judged.carried);
  EXPECT_NE(g.judged.failure.find("not lifted"), std::string::npos) << g.judged.failure;
  EXPECT_TRUE(g.outcome.arms_stowed);
  EXPECT_TRUE(g.stowed);
}

TEST(GripPhysics, APrismIsAMeshStandingOnTheFloorAndIsCarried) {
  const kinematics::RobotModel robot = Robot();
  ObjectSpec prism;
  prism.shape = ObjectShape::kPrism;  // hexagonal, 0.13 m circumradius, 0.15 m high
  prism.X_WO = {{0.56, 0.0}, 0.0};
  GripPhysics physics(prism, robot, Pose2{}, kinematics::StowedPosture(), {});
  EXPECT_NE(physics.mjcf().find("<mesh name=\"object\""), std::string::npos);
  physics.Advance(0.1);
  const PhysicsResult& settled = physics.result();
  ASSERT_FALSE(settled.trace.empty());
  // Settled where the scene put it: on the floor, its centre of mass half its height up.
  EXPECT_NEAR(settled.trace.back().clearance_m, 0.0, 0.002);
  EXPECT_NEAR(settled.trace.back().object_W.z(), 0.075, 0.002);
  EXPECT_NEAR(settled.trace.back().object_W.x(), 0.56, 0.002);
  const Gripped g = GripAtThePlannedPose(prism);
  EXPECT_TRUE(g.judged.carried) << g.judged.failure;
  EXPECT_EQ(g.outcome.failure, mission::GripFailure::kNone) << g.outcome.message;
}

// A prism at rest stays where it was put: standing on its corners' feet, a 1.1 kg octagon
// turned 22 deg neither sinks nor creeps (on the mesh's few contact points alone it sank
// 1.8 mm and crept 11 mm in 5 s, out from under the grip planned for it), nor does a
// 0.8 kg decagon (which sank 4 mm).
TEST(GripPhysics, APrismAtRestNeitherSinksNorCreeps) {
  const kinematics::RobotModel robot = Robot();
  for (const int sides : {8, 10}) {
    ObjectSpec prism;
    prism.shape = ObjectShape::kPrism;
    prism.sides = sides;
    prism.mass_kg = sides == 8 ? 1.1 : 0.8;
    prism.friction = 0.5;
    prism.X_WO = {{0.59, 0.03}, 22.0 * M_PI / 180.0};
    GripPhysics physics(prism, robot, Pose2{}, kinematics::StowedPosture(), {});
    EXPECT_NE(physics.mjcf().find("object_foot"), std::string::npos);
    physics.Advance(5.0);
    const Eigen::Vector3d at = physics.result().trace.back().object_W;
    EXPECT_NEAR(at.z(), 0.5 * prism.height_m, 0.0005) << sides;  // sunk under 0.5 mm
    EXPECT_LT((at.head<2>() - prism.X_WO.position_m).norm(), 0.0005) << sides;
  }
}

TEST(GripPhysics, AHeavierBoxThanTheSqueezeHoldsSlipsDuringTheLift) {
  ObjectSpec box;
  box.mass_kg = 3.0;  // 29 N of weight against 2 x 0.6 x 15 N = 18 N of friction
  const Gripped g = GripAtThePlannedPose(box);
  EXPECT_EQ(g.outcome.failure, mission::GripFailure::kNotLifted) << g.outcome.message;
  EXPECT_EQ(g.outcome.phase, "lift");
  EXPECT_FALSE(g.judged.lifted);
  EXPECT_FALSE(g.judged.carry_started);  // the controller never carried it
  EXPECT_TRUE(g.outcome.arms_stowed);
}

TEST(GripPhysics, ReadsTheServosTorquesAndTheBaseMovesWithItsVelocity) {
  const kinematics::RobotModel robot = Robot();
  ObjectSpec far;
  far.X_WO = {{3.0, 0.0}, 0.0};  // out of the arms' way
  GripPhysics physics(far, robot, Pose2{}, kinematics::StowedPosture(), {});
  physics.Advance(0.2);
  const robot::ArmState at_rest = physics.ReadArms();
  // Gravity-compensated arms at rest: the servos hold them with next to no torque.
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(at_rest.position_rad.left[j], kinematics::StowedPosture().left[j], 0.01);
    EXPECT_NEAR(at_rest.effort_nm.left[j], 0.0, 0.05);
  }
  // A target 0.1 rad off in the shoulder: the servo's torque is stiffness x error at first.
  kinematics::ArmPosture target = kinematics::StowedPosture();
  target.left[1] += 0.1;
  physics.SetArmTargets(target);
  physics.Advance(0.001);
  EXPECT_NEAR(physics.ReadArms().effort_nm.left[1], 40.0 * 0.1, 0.3);
  physics.SetBaseVelocity(0.2, 0.0);
  physics.Advance(0.5);
  EXPECT_NEAR(physics.BasePose().position_m.x(), 0.1, 1e-9);
  EXPECT_NEAR(physics.result().carried_m, 0.1, 1e-9);
  EXPECT_TRUE(physics.result().carry_started);
  EXPECT_FALSE(physics.result().carried);  // nothing was lifted when it began
}

TEST(GripPhysics, RejectsBadSettingsByName) {
  const kinematics::RobotModel robot = Robot();
  PhysicsConfig config;
  config.timestep_s = 0.0;
  try {
    GripPhysics physics(ObjectSpec{}, robot, Pose2{}, kinematics::StowedPosture(), config);
    FAIL() << "accepted a zero timestep";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("timestep_s"), std::string::npos) << e.what();
  }
  config = {};
  config.clearance_m = -1.0;
  EXPECT_THROW(GripPhysics(ObjectSpec{}, robot, Pose2{}, kinematics::StowedPosture(), config),
               InputError);
  config = {};
  config.control_period_s = 0.0005;  // shorter than a timestep
  EXPECT_THROW(ValidateConfig(config), InputError);
  planning::GripMotionConfig motion;
  motion.squeeze_force_n = 0.0;
  EXPECT_THROW(planning::ValidateConfig(motion), InputError);
}

}  // namespace
}  // namespace planegrip::sim

namespace planegrip::sim {
namespace {

// The judge fed a scripted carry, one observation per physics step (1 ms).
struct Script {
  PhysicsConfig config;
  PhysicsResult result;
  HeldJudge judge{config, &result};
  double t_s = 0.0;
  void Steps(int n, HeldObservation o) {
    for (int i = 0; i < n; ++i) {
      o.t_s = (t_s += config.timestep_s);
      judge.Observe(o);
    }
  }
};

// Held as the paper's box is: 57 mm clear, centred between the hands, pressed by both.
HeldObservation Held(bool moving = true) {
  HeldObservation o;
  o.clearance_m = 0.057;
  o.along = 0.5;
  o.force_n = {15.0, 15.0};
  o.base_moving = moving;
  return o;
}

TEST(HeldJudge, AnObjectHeldFromTheCarryOnIsCarried) {
  Script s;
  s.Steps(500, Held(false));  // lifted, before the carry
  s.Steps(6000, Held());
  EXPECT_EQ(s.result.held, HeldFailure::kNone);
  EXPECT_TRUE(s.result.lifted);
  EXPECT_TRUE(s.result.carry_started);
  EXPECT_TRUE(s.result.carried);
  EXPECT_EQ(s.result.failure, "");
}

TEST(HeldJudge, AnObjectNotClearWhenTheCarryBeginsWasNotLifted) {
  Script s;
  HeldObservation low = Held();
  low.clearance_m = 0.029;  // 1 mm short of the 30 mm that held means
  s.Steps(10, low);
  EXPECT_EQ(s.result.held, HeldFailure::kNotLifted);
  EXPECT_FALSE(s.result.carried);
  EXPECT_NE(s.result.failure.find("29 mm"), std::string::npos) << s.result.failure;
}

TEST(HeldJudge, ComingDownBelowTheClearanceInTheCarryIsAFailure) {
  Script at_the_edge, below;
  HeldObservation edge = Held();
  edge.clearance_m = 0.030;  // exactly the bound: still held
  at_the_edge.Steps(100, Held());
  at_the_edge.Steps(100, edge);
  EXPECT_EQ(at_the_edge.result.held, HeldFailure::kNone);
  HeldObservation low = Held();
  low.clearance_m = 0.0295;
  below.Steps(100, Held());
  below.Steps(1, low);
  EXPECT_EQ(below.result.held, HeldFailure::kCameDown);
  EXPECT_NEAR(below.result.failure_time_s, 0.101, 1e-9);
}

TEST(HeldJudge, ACentreOfMassOutsideTheTipsIsOutOfTheHands) {
  for (const double along : {0.0, 1.0, 1.5, -0.2}) {
    Script s;
    HeldObservation out = Held();
    out.along = along;
    s.Steps(100, Held());
    s.Steps(1, out);
    EXPECT_EQ(s.result.held, HeldFailure::kOutOfHands) << along;
  }
  Script inside;
  HeldObservation near_the_tip = Held();
  near_the_tip.along = 0.999;
  inside.Steps(100, Held());
  inside.Steps(100, near_the_tip);
  EXPECT_EQ(inside.result.held, HeldFailure::kNone);
}

TEST(HeldJudge, AHandOffTheObjectLongerThanTheLimitHasLetGo) {
  // contact_loss_s = 50 ms: 50 steps without force are a flicker, 51 a hand let go.
  HeldObservation right_off = Held();
  right_off.force_n[1] = 0.0;
  Script flicker, lost;
  flicker.Steps(100, Held());
  flicker.Steps(50, right_off);
  flicker.Steps(100, Held());
  EXPECT_EQ(flicker.result.held, HeldFailure::kNone);
  lost.Steps(100, Held());
  lost.Steps(51, right_off);
  EXPECT_EQ(lost.result.held, HeldFailure::kLostTouch);
  EXPECT_NE(lost.result.failure.find("right hand"), std::string::npos) << lost.result.failure;
}

TEST(HeldJudge, MovingMoreThanTheSlipLimitInTheHandsIsAFailure) {
  Script within, beyond;
  HeldObservation moved = Held();
  moved.offset = {0.0, 0.0, -0.029};
  within.Steps(100, Held());
  within.Steps(100, moved);
  EXPECT_EQ(within.result.held, HeldFailure::kNone);
  EXPECT_NEAR(within.result.max_slip_m, 0.029, 1e-12);
  moved.offset = {0.0, 0.031, 0.0};
  beyond.Steps(100, Held());
  beyond.Steps(1, moved);
  EXPECT_EQ(beyond.result.held, HeldFailure::kSlid);
}

TEST(HeldJudge, AnObjectLeaningInTheHandsIsNotHeld) {
  // max_tilt_rad = 10 deg: a box pitched about the squeeze line, its lowest edge still clear.
  constexpr double kDeg = M_PI / 180.0;
  Script within, beyond, at_the_start;
  HeldObservation leaning = Held();
  leaning.tilt_rad = 9.0 * kDeg;
  within.Steps(100, Held());
  within.Steps(100, leaning);
  EXPECT_EQ(within.result.held, HeldFailure::kNone);
  EXPECT_NEAR(within.result.max_tilt_rad, 9.0 * kDeg, 1e-12);
  leaning.tilt_rad = 11.0 * kDeg;
  beyond.Steps(100, Held());
  beyond.Steps(1, leaning);
  EXPECT_EQ(beyond.result.held, HeldFailure::kTilted);
  EXPECT_NE(beyond.result.failure.find("leans 11 deg"), std::string::npos) << beyond.result.failure;
  at_the_start.Steps(10, leaning);  // already leaning when the carry begins: never lifted
  EXPECT_EQ(at_the_start.result.held, HeldFailure::kNotLifted);
  EXPECT_FALSE(at_the_start.result.carried);
}

TEST(HeldJudge, TheFirstFailureIsTheVerdictAndACarryThatNeverBeganIsNone) {
  Script s;
  HeldObservation slid = Held();
  slid.offset = {0.0, 0.0, -0.04};
  s.Steps(100, Held());
  s.Steps(1, slid);
  slid.clearance_m = 0.0;  // then it falls: the verdict stays the slip
  s.Steps(100, slid);
  EXPECT_EQ(s.result.held, HeldFailure::kSlid);
  Script never;
  never.Steps(1000, Held(false));
  never.judge.Finish();
  EXPECT_EQ(never.result.held, HeldFailure::kNotCarried);
  EXPECT_TRUE(never.result.lifted);
  EXPECT_NE(never.result.failure.find("never carried"), std::string::npos);
  Script unstable;
  unstable.Steps(100, Held());
  unstable.judge.Unstable(0.2);
  unstable.Steps(100, Held());
  EXPECT_EQ(unstable.result.held, HeldFailure::kUnstable);
}

// The physics itself at the edge of friction. Two hands squeezing with N each hold a box of
// mass m when 2 mu N >= m g: mu_min = m g / (2 N), with N the squeeze the judge measures when
// the carry begins. At 1.1 mu_min the box must be carried, at 0.9 mu_min it must not be lifted.
// The 10 % margin: N varies by 2 % between runs (16.3 to 16.8 N), and MuJoCo's soft contacts
// let the box creep 5 mm at 1.03 mu_min while still holding it, and fail at 0.94 mu_min; a
// friction 20 % off in the model moves one of the two cases across.
TEST(GripPhysics, TheBoxHoldsJustAboveTheFrictionItsSqueezeNeedsAndSlipsJustBelow) {
  ObjectSpec box;  // 0.4 kg
  const Gripped reference = GripAtThePlannedPose(box);
  ASSERT_EQ(reference.judged.held, HeldFailure::kNone) << reference.judged.failure;
  const double squeeze =
      0.5 * (reference.judged.squeeze_force_left_n + reference.judged.squeeze_force_right_n);
  ASSERT_NEAR(squeeze, 16.5, 1.5);
  const double mu_min = box.mass_kg * 9.81 / (2.0 * squeeze);
  box.friction = 1.1 * mu_min;
  const Gripped above = GripAtThePlannedPose(box);
  EXPECT_EQ(above.judged.held, HeldFailure::kNone)
      << "mu " << box.friction << ": " << above.judged.failure;
  box.friction = 0.9 * mu_min;
  const Gripped below = GripAtThePlannedPose(box);
  EXPECT_NE(below.judged.held, HeldFailure::kNone) << "mu " << box.friction;
  EXPECT_FALSE(below.judged.lifted);
}

}  // namespace
}  // namespace planegrip::sim
