#include "planegrip/mission/grip_controller.hpp"

#include <gtest/gtest.h>

#include <random>

#include "planegrip/core/error.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::mission {
namespace {

kinematics::RobotModel Model() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

// The paper box's grip, planned from its true side faces with the robot at the origin.
planning::GripMotion PaperBoxMotion(const kinematics::RobotModel& model) {
  const sim::ObjectSpec box;
  std::vector<planning::GripFace> faces;
  for (const sim::SceneFace& f : sim::ObjectFaces(box, Pose2{})) {
    if (f.name == "left" || f.name == "right") faces.push_back(io::ToGripFace(f));
  }
  planning::GripPlannerConfig grip;
  grip.reach_past_m = 0.04;
  const planning::GripPlan plan =
      planning::PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, model, grip);
  EXPECT_EQ(plan.status, planning::GripStatus::kOk);
  return planning::PlanGripMotion(plan, 0.15, model, grip, {});
}

// A robot whose joints follow their targets at once and whose efforts are J^T F for a
// scripted force F on each tip: each hand's face stands `face_offset_m` past where the motion
// expects it (pressing into it gives stiffness x depth along the push); once the tips have
// risen 10 mm above where they met their faces, they bear `weight_n` between them. Faults are
// scripted by the time since the carry began (the base's first motion).
class ScriptedRobot : public Robot {
 public:
  ScriptedRobot(const kinematics::RobotModel& model, const planning::GripMotion& motion)
      : model_(model), motion_(motion), q_(kinematics::StowedPosture()) {}

  double face_offset_m = 0.0;
  double face_stiffness_n_per_m = 3000.0;
  double weight_n = 3.9;
  double weight_on_push = 0.0;  ///< the weight each hand bears per newton of push, if above
  double lose_right_hand_after_s = -1.0;  ///< the right face vanishes this long into the carry
  double drop_after_s = -1.0;             ///< the weight goes this long into the carry
  double drop_to_fraction = 0.0;          ///< to this fraction of itself
  /// This long into the carry each hand's push becomes `push_after_n` (< 0: never).
  double push_change_after_s = -1.0;
  double push_after_n = 0.0;
  /// This long into the carry the right hand alone bears `right_weight_on_push` N per N of
  /// its push (< 0: never).
  double right_slips_after_s = -1.0;
  double right_weight_on_push = 0.0;
  double right_weight_n = 0.0;  ///< or, when above 0, bears this many N whatever its push
  /// After the lift, each hand's vertical force is this instead (NaN: the weight's share).
  std::array<double, 2> lifted_z_n{std::nan(""), std::nan("")};
  /// Above where it met its face, each tip reports only this fraction of its rise (the weight
  /// holds the servos down: their measured angles lag the targets), and its joints' efforts
  /// as they are, however large.
  double rise_fraction = 1.0;
  double effort_limit_nm = 1e9;  ///< the servos' torque limit (the efforts saturate there)
  /// A hand moving along its push feels its own damping: this many N s/m of its speed.
  double free_damping_n_s_per_m = 0.0;
  /// ... which it reaches over this many cycles of moving along its push (its servo getting up
  /// to speed).
  int damping_rise_cycles = 1;
  int stop_after_cycles = -1;  ///< Cycle() fails from this cycle on

  sensor::DepthImage Observe() override { return {}; }
  Pose2 MoveTo(const Pose2& target) override { return odometry_ = target; }
  Pose2 Odometry() const override { return odometry_; }
  void SetBaseVelocity(double forward_m_s, double) override {
    forward_m_s_ = forward_m_s;
    if (forward_m_s != 0.0 && carry_start_s_ < 0.0) carry_start_s_ = time_s_;
  }
  bool SetArmTargets(const kinematics::ArmPosture& targets) override {
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d before = Tip(side);
      previous_tip_[side] = before;
    }
    q_ = targets;
    return true;
  }
  ArmState ReadArms() const override {
    ArmState state;
    state.position_rad = q_;
    for (int side = 0; side < 2; ++side) {
      const double rise = std::isnan(contact_z_[side]) ? 0.0 : Tip(side).z() - contact_z_[side];
      if (rise_fraction < 1.0 && rise > 0.0) {
        std::array<double, 4>& q = side == 0 ? state.position_rad.left : state.position_rad.right;
        const double yaw = side == 0 ? motion_.yaw_left_rad : motion_.yaw_right_rad;
        const Eigen::Vector3d sagged =
            Tip(side) - (1.0 - rise_fraction) * rise * Eigen::Vector3d::UnitZ();
        planning::NearestLegIk(Leg(side), sagged, yaw, q, &q);
      }
    }
    for (int side = 0; side < 2; ++side) {
      // The efforts where the joints are (as reported), each within the servo's limit.
      const Eigen::Vector4d tau =
          planning::TipJacobian(Leg(side),
                                side == 0 ? state.position_rad.left : state.position_rad.right)
              .transpose() *
          Force(side);
      for (int j = 0; j < 4; ++j) {
        (side == 0 ? state.effort_nm.left : state.effort_nm.right)[j] =
            std::clamp(tau[j], -effort_limit_nm, effort_limit_nm);
      }
    }
    return state;
  }
  double ControlPeriod() const override { return 0.01; }
  bool Cycle() override {
    ++cycles;
    if (stop_after_cycles >= 0 && cycles > stop_after_cycles) return false;
    time_s_ += 0.01;
    odometry_.position_m.x() += forward_m_s_ * 0.01;
    // How long each tip has moved along its push (its servo's speed builds up over it).
    for (int side = 0; side < 2; ++side) {
      const bool moving = (Tip(side) - previous_tip_[side]).dot(Push(side)) > 1e-6;
      moving_cycles_[side] = moving ? moving_cycles_[side] + 1 : 0;
    }
    // Where each tip first met its face: the face's contact height.
    for (int side = 0; side < 2; ++side) {
      if (std::isnan(contact_z_[side]) && Depth(side) > 0.0) contact_z_[side] = Tip(side).z();
    }
    return true;
  }
  void EmergencyStop() override { stop_after_cycles = 0; }

  int cycles = 0;
  double forward_m_s() const { return forward_m_s_; }

 private:
  const kinematics::LegModel& Leg(int side) const {
    return model_.legs[side == 0 ? model_.left_hand : model_.right_hand];
  }
  const std::array<double, 4>& Q(int side) const { return side == 0 ? q_.left : q_.right; }
  Eigen::Vector3d Tip(int side) const {
    return kinematics::ForwardKinematics(Leg(side), Q(side)).translation();
  }
  const Eigen::Vector3d& Push(int side) const {
    return side == 0 ? motion_.push_left_B : motion_.push_right_B;
  }
  double Depth(int side) const {
    const Eigen::Vector3d face =
        (side == 0 ? motion_.tip_left_B : motion_.tip_right_B) + face_offset_m * Push(side);
    return (Tip(side) - face).dot(Push(side));
  }
  double Carried() const { return carry_start_s_ < 0.0 ? -1.0 : time_s_ - carry_start_s_; }
  Eigen::Vector3d Force(int side) const {
    if (side == 1 && lose_right_hand_after_s >= 0.0 && Carried() > lose_right_hand_after_s) {
      return Eigen::Vector3d::Zero();
    }
    const double depth = Depth(side);
    if (depth <= 0.0) {  // moving freely: its damping, along its push
      const double speed = (Tip(side) - previous_tip_[side]).dot(Push(side)) / 0.01;
      const double up = std::min(
          1.0, static_cast<double>(moving_cycles_[side]) / std::max(1, damping_rise_cycles));
      return free_damping_n_s_per_m * up * std::max(speed, 0.0) * Push(side);
    }
    double push = face_stiffness_n_per_m * depth;
    if (push_change_after_s >= 0.0 && Carried() > push_change_after_s) push = push_after_n;
    Eigen::Vector3d f = push * Push(side);
    const bool dropped = drop_after_s >= 0.0 && Carried() > drop_after_s;
    if (!std::isnan(contact_z_[side]) && Tip(side).z() > contact_z_[side] + 0.01) {
      double z = weight_on_push > 0.0 ? weight_on_push * push : 0.5 * weight_n;
      if (dropped) z *= drop_to_fraction;
      if (side == 1 && right_slips_after_s >= 0.0 && Carried() > right_slips_after_s) {
        z = right_weight_n > 0.0 ? right_weight_n : right_weight_on_push * push;
      }
      if (!std::isnan(lifted_z_n[side])) z = lifted_z_n[side];
      f.z() += z;
    }
    return f;
  }

  kinematics::RobotModel model_;
  planning::GripMotion motion_;
  kinematics::ArmPosture q_;
  Pose2 odometry_;
  double forward_m_s_ = 0.0, time_s_ = 0.0, carry_start_s_ = -1.0;
  std::array<double, 2> contact_z_{std::nan(""), std::nan("")};
  std::array<Eigen::Vector3d, 2> previous_tip_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<int, 2> moving_cycles_{0, 0};
};

struct Fixture {
  kinematics::RobotModel model = Model();
  planning::GripMotion motion = PaperBoxMotion(model);
  ScriptedRobot robot{model, motion};
  GripControllerConfig config;
  GripOutcome Run() {
    GripController dut(&robot, model, config);
    return dut.Run(motion);
  }
};

TEST(SensedTipForce, RecoversTheForceFromItsJointTorques) {
  const kinematics::RobotModel model = Model();
  const kinematics::LegModel& leg = model.legs[model.left_hand];
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::array<double, 4> q = kinematics::StowedPosture().left;
    for (double& a : q) a += 0.3 * u(rng);
    const Eigen::Vector3d F(10 * u(rng), 10 * u(rng), 10 * u(rng));
    const Eigen::Vector4d tau = planning::TipJacobian(leg, q).transpose() * F;
    const Eigen::Vector3d sensed = SensedTipForce(leg, q, {tau[0], tau[1], tau[2], tau[3]});
    EXPECT_LT((sensed - F).norm(), 1e-6) << trial;
  }
}

TEST(GripController, FeelsEachFaceWhereItIsFromTheEfforts) {
  Fixture f;
  f.robot.face_offset_m = 0.012;  // the map put the faces 12 mm short
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
  // The hands close 0.4 mm a cycle (40 mm/s at 100 Hz): 30 cycles reach the face, and the
  // 31st presses 0.4 mm into it, 1.2 N at 3000 N/m, over the 1 N that is contact. The rise
  // began there, so the contact is 12.4 mm past the map's face (at 2 N it would be 12.8).
  for (int side = 0; side < 2; ++side) EXPECT_NEAR(out.contact_travel_m[side], 0.0124, 1e-4);
  EXPECT_TRUE(out.lifted);
  EXPECT_TRUE(out.carried);
  EXPECT_NEAR(out.lift_load_n, 3.9, 1e-6);
  EXPECT_GT(out.squeeze_force_n[0], 5.0);  // pressing into the face, as commanded
  // The carry: 1 m at a minimum-jerk profile, then stopped.
  EXPECT_EQ(f.robot.forward_m_s(), 0.0);
  EXPECT_NEAR(f.robot.Odometry().position_m.x(), 1.0, 1e-9);
  EXPECT_EQ(out.cycles, f.robot.cycles);
}

TEST(GripController, AFaceBeyondReachIsNoFaceAndTheArmsAreStowed) {
  Fixture f;
  f.robot.face_offset_m = 0.06;  // beyond the 40 mm it may close past the map's face
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNoFace);
  EXPECT_EQ(out.phase, "close");
  EXPECT_NE(out.message.find("found no face"), std::string::npos) << out.message;
  EXPECT_TRUE(out.arms_stowed);
  EXPECT_TRUE(GripController(&f.robot, f.model, {}).ArmsStowed());
}

TEST(GripController, HandsThatBearNoWeightAfterTheLiftDidNotLiftIt) {
  Fixture f;
  f.robot.weight_n = 0.2;  // below the 0.5 N that holding anything shows
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNotLifted);
  EXPECT_EQ(out.phase, "lift");
  EXPECT_FALSE(out.lifted);
  EXPECT_TRUE(out.arms_stowed);
}

TEST(GripController, AGripAtTheLimitOfFrictionIsNotLifted) {
  Fixture f;
  f.robot.weight_on_push = 0.55;  // each hand bears 0.55 N per N of push: over the 0.5 believed
  GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNotLifted);
  EXPECT_NE(out.message.find("friction"), std::string::npos) << out.message;
  // Within friction with its safety factor (0.3 < 0.5 / 1.5): lifted, no harder squeeze.
  Fixture within;
  within.robot.weight_on_push = 0.30;
  out = within.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
}

// Near the limit of friction after the lift is not proven: a hand bearing 1.1 x
// friction_coefficient / lift_friction_margin (1.2) of its push may have slid up its face,
// 0.9 x is lifted (the safety factor 1: no harder squeeze asked for either).
TEST(GripController, ALiftNearTheLimitOfFrictionIsNotProven) {
  for (const double k : {0.9, 1.1}) {
    Fixture f;
    f.config.friction_safety = 1.0;
    EXPECT_EQ(f.config.lift_friction_margin, 1.2);  // the default, pinned
    f.robot.weight_on_push = k * f.config.friction_coefficient / 1.2;
    const GripOutcome out = f.Run();
    EXPECT_EQ(out.failure, k < 1.0 ? GripFailure::kNone : GripFailure::kNotLifted)
        << k << ": " << out.message;
    if (k > 1.0) {
      EXPECT_NE(out.message.find("near the limit of friction"), std::string::npos) << out.message;
      EXPECT_FALSE(out.lifted);
      EXPECT_TRUE(out.arms_stowed);
    }
  }
}

TEST(GripController, AHandThatLosesItsFaceInTheCarryLetsGo) {
  Fixture f;
  f.robot.lose_right_hand_after_s = 1.0;
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kLostContact);
  EXPECT_EQ(out.phase, "carry");
  EXPECT_NE(out.message.find("right hand"), std::string::npos) << out.message;
  EXPECT_TRUE(out.lifted);
  EXPECT_FALSE(out.carried);
  EXPECT_EQ(f.robot.forward_m_s(), 0.0);  // the base stopped
  EXPECT_LT(f.robot.Odometry().position_m.x(), 0.5);
  EXPECT_TRUE(out.arms_stowed);
}

TEST(GripController, ALoadThatFallsInTheCarryIsADrop) {
  Fixture f;
  f.robot.drop_after_s = 2.0;
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kDropped);
  EXPECT_EQ(out.phase, "carry");
  EXPECT_NE(out.message.find("load fell"), std::string::npos) << out.message;
  // Noticed within the fault time (50 ms) and a cycle of the drop: the base stopped short.
  EXPECT_EQ(f.robot.forward_m_s(), 0.0);
  EXPECT_LT(f.robot.Odometry().position_m.x(), 0.9);
  EXPECT_TRUE(out.arms_stowed);
}

// Each threshold at 0.9 and 1.1 times itself (tests that bite, issue 35).

// The drop: the load falling to 0.9 x drop_fraction (25 %) of the lifted load is a drop, to
// 1.1 x it is not.
TEST(GripController, TheDropThresholdIsAQuarterOfTheLiftedLoad) {
  for (const double k : {0.9, 1.1}) {
    Fixture f;
    f.robot.drop_after_s = 2.0;
    f.robot.drop_to_fraction = k * GripControllerConfig{}.drop_fraction;
    const GripOutcome out = f.Run();
    EXPECT_EQ(out.failure, k < 1.0 ? GripFailure::kDropped : GripFailure::kNone)
        << k << ": " << out.message;
  }
}

// A hand whose push falls to 0.9 x lost_push_fraction (30 %) of the planned squeeze has let go;
// at 1.1 x it still holds.
TEST(GripController, ALostPushIsUnderAThirdOfTheSqueeze) {
  for (const double k : {0.9, 1.1}) {
    Fixture f;
    f.robot.weight_n = 2.0;  // 1 N a hand: within friction at either push
    f.robot.push_change_after_s = 1.0;
    f.robot.push_after_n =
        k * GripControllerConfig{}.lost_push_fraction * f.motion.config.squeeze_force_n;
    const GripOutcome out = f.Run();
    EXPECT_EQ(out.failure, k < 1.0 ? GripFailure::kLostContact : GripFailure::kNone)
        << k << ": " << out.message;
  }
}

// One hand at the limit of friction while the other holds: its own timer, not shared.
// Slip felt in the carry is answered: the controller squeezes harder (resqueeze_factor 1.5)
// while its predicted efforts allow, up to max_resqueezes (2) times, then sets it down.
TEST(GripController, SlippingInTheCarryIsAnsweredBySqueezingHarder) {
  Fixture plain;
  const GripOutcome held = plain.Run();
  ASSERT_EQ(held.failure, GripFailure::kNone) << held.message;
  EXPECT_EQ(held.resqueezes, 0);
  const double push = held.squeeze_force_n[1];  // the right hand's, as held
  const double planned = held.commanded_squeeze_n;
  // 0.6 N per N of push: over the 0.5 believed; 1.5 times the squeeze brings it to 0.4.
  Fixture f;
  f.robot.right_slips_after_s = 1.0;
  f.robot.right_weight_n = 0.6 * push;
  GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
  EXPECT_EQ(out.resqueezes, 1);
  EXPECT_NEAR(out.commanded_squeeze_n, 1.5 * planned, 1e-9);
  EXPECT_TRUE(out.carried);
  // Not allowed to squeeze harder: the slip sets it down, as before.
  Fixture never;
  never.config.max_resqueezes = 0;
  never.robot.right_slips_after_s = 1.0;
  never.robot.right_weight_n = 0.6 * push;
  out = never.Run();
  EXPECT_EQ(out.failure, GripFailure::kSlipping) << out.message;
  EXPECT_NE(out.message.find("right hand"), std::string::npos) << out.message;
  // 1.3 N per N: 0.58 after two raises (2.25 times), still slipping: set down after the
  // second.
  Fixture heavy;
  heavy.robot.right_slips_after_s = 1.0;
  heavy.robot.right_weight_n = 1.3 * push;
  out = heavy.Run();
  EXPECT_EQ(out.failure, GripFailure::kSlipping) << out.message;
  EXPECT_EQ(out.resqueezes, 2);
  EXPECT_NE(out.message.find("2 times already"), std::string::npos) << out.message;
  EXPECT_TRUE(out.arms_stowed);
}

// Weighed after the lift: a load that the squeeze holds, but without the safety factor
// (1.5 at friction 0.5), is squeezed for; one the arms cannot squeeze for is too heavy.
TEST(GripController, TheHandsSqueezeForTheWeightTheyMeasure) {
  Fixture plain;
  const GripOutcome held = plain.Run();
  ASSERT_EQ(held.failure, GripFailure::kNone) << held.message;
  const double planned = held.commanded_squeeze_n;
  const double push = std::min(held.squeeze_force_n[0], held.squeeze_force_n[1]);  // sensed
  // Each hand bears 0.4 of its push: within friction, but the safety factor needs
  // 0.5 x 0.8 x push x 1.5 / 0.5 = 1.2 times the push.
  Fixture f;
  f.robot.lifted_z_n = {0.4 * push, 0.4 * push};
  GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
  EXPECT_EQ(out.resqueezes, 1);
  EXPECT_NEAR(out.commanded_squeeze_n, 1.2 * planned, 0.02 * planned);
  EXPECT_NEAR(out.measured_mass_kg, 0.8 * push / 9.81, 0.01 * push);
  // Within the safety factor already (0.3: 0.9 times the push): no raise.
  Fixture light;
  light.robot.lifted_z_n = {0.3 * push, 0.3 * push};
  out = light.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
  EXPECT_EQ(out.resqueezes, 0);
  // The raise the weight needs would take a joint past 90 % of its limit: too heavy, set down.
  Fixture weak;
  weak.robot.lifted_z_n = {0.4 * push, 0.4 * push};
  weak.config.effort_limit_nm = 1.0;
  out = weak.Run();
  EXPECT_EQ(out.failure, GripFailure::kTooHeavy) << out.message;
  EXPECT_NE(out.message.find("would need"), std::string::npos) << out.message;
  EXPECT_TRUE(out.arms_stowed);
}

TEST(GripController, OneHandAloneAtTheLimitOfFrictionIsASlip) {
  for (const double k : {0.9, 1.1}) {
    Fixture f;
    f.robot.right_slips_after_s = 1.0;
    f.robot.right_weight_on_push = k * GripControllerConfig{}.friction_coefficient;
    const GripOutcome out = f.Run();
    if (k > 1.0) {
      EXPECT_EQ(out.failure, GripFailure::kSlipping) << out.message;
      EXPECT_NE(out.message.find("right hand"), std::string::npos) << out.message;
      EXPECT_EQ(out.phase, "carry");
    } else {
      EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
    }
  }
}

// The weight borne is the hands' vertical forces summed with their signs: a hand pushing
// down does not count as bearing weight.
TEST(GripController, TheLiftLoadIsTheSignedSumOfTheHandsVerticalForces) {
  Fixture f;
  f.robot.lifted_z_n = {0.8, -0.6};  // 0.2 N borne: less than the 0.5 N of holding anything
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNotLifted) << out.message;
  EXPECT_NEAR(out.lift_load_n, 0.2, 1e-6);
  Fixture both;
  both.robot.lifted_z_n = {0.3, 0.3};
  EXPECT_EQ(both.Run().failure, GripFailure::kNone);
}

// A hand getting up to speed pushes on its own damping, rising from nothing to its free push:
// the first window of closing is not taken for a face (nor for the baseline).
TEST(GripController, TheHandsFirstPushOnItsOwnDampingIsNoFace) {
  Fixture f;
  f.robot.face_offset_m = 0.012;
  // 4.8 N at the close's 40 mm/s, reached over 12 cycles: 0.4 N a cycle, a rise of 1.2 N
  // over the median of the window before while it builds up, over the 1 N that is contact.
  f.robot.free_damping_n_s_per_m = 120.0;
  f.robot.damping_rise_cycles = 12;
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kNone) << out.message;
  // The face, not the damping: within 2.5 mm of where it is (the hand's own push, 4.8 N,
  // adds to the baseline the face's rise must clear).
  for (int side = 0; side < 2; ++side) EXPECT_NEAR(out.contact_travel_m[side], 0.012, 0.0025);
}

// The lift proven by the hands' own heights (issue 27): each tip, by its measured joint
// angles, must rise at least min_rise_fraction (half) of the planned lift. Below it, with the
// joints short of their effort limits, the object was not lifted; at their limits, it is too
// heavy for the arms. Either way it is set down and the arms stowed.
TEST(GripController, AHandThatDoesNotRiseDidNotLiftTheObject) {
  const double threshold = GripControllerConfig{}.min_rise_fraction;
  for (const double k : {0.9, 1.1}) {
    Fixture f;
    f.robot.rise_fraction = k * threshold;
    const GripOutcome out = f.Run();
    EXPECT_EQ(out.failure, k < 1.0 ? GripFailure::kNotLifted : GripFailure::kNone)
        << k << ": " << out.message;
    EXPECT_NEAR(out.lift_rise_m[0], k * threshold * (f.motion.lift_m - 0.0), 0.012) << k;
    EXPECT_NE(out.lift_judgement.find("hands rose"), std::string::npos) << out.lift_judgement;
    if (k < 1.0) {
      EXPECT_NE(out.message.find("not lifted"), std::string::npos) << out.message;
      EXPECT_TRUE(out.arms_stowed);
    }
  }
}

TEST(GripController, AnObjectTheSaggingArmsCannotRaiseIsTooHeavyAndItsMassIsMeasured) {
  Fixture f;
  f.robot.rise_fraction = 0.3;
  f.robot.weight_n = 200.0;  // 20 kg: its share takes a joint to the servos' 20 N m
  f.robot.effort_limit_nm = 20.0;
  GripControllerConfig lax;
  lax.friction_coefficient = 2.0;  // this test's subject is the rise, not the friction
  GripController dut(&f.robot, f.model, lax);
  const GripOutcome out = dut.Run(f.motion);
  EXPECT_EQ(out.failure, GripFailure::kTooHeavy) << out.message;
  EXPECT_EQ(to_string(out.failure), "too_heavy");
  EXPECT_NE(out.message.find("too heavy"), std::string::npos) << out.message;
  EXPECT_GT(out.measured_mass_kg, 2.0);  // what saturated servos can sense: a lower bound
  EXPECT_TRUE(out.arms_stowed);
  // The set-down came before letting go: the phases after the lift are stow's.
  EXPECT_FALSE(out.lifted);
}

TEST(GripController, ARobotThatStopsEndsTheGripAtOnce) {
  Fixture f;
  f.robot.stop_after_cycles = 120;  // during "turn" (after 50 cycles of settling)
  const GripOutcome out = f.Run();
  EXPECT_EQ(out.failure, GripFailure::kStopped);
  EXPECT_EQ(out.phase, "turn");
  EXPECT_EQ(f.robot.cycles, 121);  // no cycle more: no release, no stow
  EXPECT_FALSE(out.arms_stowed);
}

TEST(GripController, RejectsBadSettingsByName) {
  const kinematics::RobotModel model = Model();
  const planning::GripMotion motion = PaperBoxMotion(model);
  ScriptedRobot robot(model, motion);
  GripControllerConfig config;
  config.friction_coefficient = 0.0;
  try {
    GripController dut(&robot, model, config);
    FAIL() << "accepted a zero friction coefficient";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("friction_coefficient"), std::string::npos) << e.what();
  }
  for (const double margin : {0.9, 3.5}) {  // below 1 would trust a grip past the limit
    GripControllerConfig bad;
    bad.lift_friction_margin = margin;
    try {
      GripController dut(&robot, model, bad);
      FAIL() << "accepted a lift friction margin of " << margin;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("lift_friction_margin"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace planegrip::mission
