#include "planegrip/kinematics/leg_ik.hpp"

#include <gtest/gtest.h>

#include <random>

#include "planegrip/io/robot_loader.hpp"

namespace planegrip::kinematics {
namespace {

RobotModel Robot() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

std::array<double, 4> RandomWithinLimits(const LegModel& leg, std::mt19937* rng) {
  std::array<double, 4> q;
  for (int j = 0; j < 4; ++j) {
    q[j] = std::uniform_real_distribution<double>(leg.limits[j].lower_rad,
                                                  leg.limits[j].upper_rad)(*rng);
  }
  return q;
}

double HandYaw(const Eigen::Isometry3d& X_BT) {
  const Eigen::Vector3d x = X_BT.linear().col(0);
  return std::atan2(x.y(), x.x());
}

TEST(SolveLegIk, ForwardOfInverseIsTheTargetOverThousandsOfRandomTargets) {
  const RobotModel robot = Robot();
  std::mt19937 rng(11);
  int several_branches = 0;  // targets reached by more than one branch (elbow up and down)
  for (const LegModel& leg : robot.legs) {
    for (int trial = 0; trial < 2000; ++trial) {
      const std::array<double, 4> q = RandomWithinLimits(leg, &rng);
      const Eigen::Isometry3d X_BT = ForwardKinematics(leg, q);
      const LegIkResult dut = SolveLegIk(leg, X_BT.translation(), HandYaw(X_BT));
      ASSERT_EQ(dut.status, IkStatus::kOk) << leg.name << " trial " << trial;
      bool found_original = false;
      for (const LegIkSolution& s : dut.solutions) {
        const Eigen::Isometry3d back = ForwardKinematics(leg, s.q);
        EXPECT_LT((back.translation() - X_BT.translation()).norm(), 1e-9);
        EXPECT_NEAR(std::remainder(HandYaw(back) - HandYaw(X_BT), 2 * M_PI), 0.0, 1e-9);
        EXPECT_NEAR(back.linear().col(2).z(), 1.0, 1e-9) << "the hand must stay level";
        bool same = true;
        for (int j = 0; j < 4; ++j)
          same = same && std::abs(std::remainder(s.q[j] - q[j], 2 * M_PI)) < 1e-6;
        found_original = found_original || same;
      }
      EXPECT_TRUE(found_original) << "the branch the pose came from is among the solutions";
      several_branches += dut.solutions.size() > 1;
    }
  }
  EXPECT_GT(several_branches, 0);  // a solver that returned only one branch would fail
}

TEST(SolveLegIk, ReportsWhyItFails) {
  const RobotModel robot = Robot();
  const LegModel& leg = robot.legs[robot.left_hand];
  const LegIkResult far = SolveLegIk(leg, leg.p_BH + Eigen::Vector3d(0.5, 0, 0), 0.0);
  EXPECT_EQ(far.status, IkStatus::kUnreachable);
  EXPECT_NE(far.reason.find("beyond"), std::string::npos);
  EXPECT_TRUE(far.solutions.empty());
  // Straight behind the hip and low: reachable only reaching back, beyond the hip yaw limit.
  const LegIkResult behind = SolveLegIk(leg, leg.p_BH + Eigen::Vector3d(-0.16, 0, -0.05), M_PI);
  EXPECT_EQ(behind.status, IkStatus::kOutsideJointLimits);
  EXPECT_FALSE(behind.solutions.empty());
  for (const LegIkSolution& s : behind.solutions) EXPECT_FALSE(s.within_limits);
}

TEST(SolveLegIk, ReturnsBothElbowBranches) {
  const RobotModel robot = Robot();
  const LegModel& leg = robot.legs[robot.left_hand];
  const LegIkResult dut = SolveLegIk(leg, leg.p_BH + Eigen::Vector3d(0.15, 0.0, -0.05), 0.0);
  ASSERT_EQ(dut.status, IkStatus::kOk);
  int up = 0, down = 0;
  for (const auto& s : dut.solutions) (s.elbow_up ? up : down) += 1;
  EXPECT_EQ(up, 2);  // forward and reaching back
  EXPECT_EQ(down, 2);
  EXPECT_TRUE(dut.solutions[dut.best].elbow_up);
}

}  // namespace
}  // namespace planegrip::kinematics

namespace planegrip::kinematics {
namespace {

RobotModel ShippedRobot() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

TEST(ClampToLimits, ClampsOnlyWhatIsOutsideAndSaysSo) {
  const RobotModel robot = ShippedRobot();
  ArmPosture q = StowedPosture();
  EXPECT_TRUE(ClampToLimits(robot, &q));
  EXPECT_EQ(q.left, StowedPosture().left);
  const JointLimits& shoulder = robot.legs[robot.right_hand].limits[1];
  q.right[1] = shoulder.upper_rad + 0.5;
  EXPECT_FALSE(ClampToLimits(robot, &q));
  EXPECT_EQ(q.right[1], shoulder.upper_rad);
  EXPECT_EQ(q.left, StowedPosture().left);  // the other hand untouched
}

TEST(LegsInProtocolOrder, PutsTheShippedLegsInFrontLeftFrontRightHindLeftHindRightOrder) {
  const RobotModel robot = ShippedRobot();
  const std::array<int, 4> legs = LegsInProtocolOrder(robot);
  const char* names[4] = {"fl", "fr", "hl", "hr"};
  for (int k = 0; k < 4; ++k) {
    ASSERT_GE(legs[k], 0) << names[k];
    EXPECT_EQ(robot.legs[legs[k]].name, names[k]);
  }
  EXPECT_EQ(legs[0], robot.left_hand);
  EXPECT_EQ(legs[1], robot.right_hand);
  RobotModel no_hind = robot;
  no_hind.legs[legs[3]].name = "xx";
  EXPECT_EQ(LegsInProtocolOrder(no_hind)[3], -1);
}

}  // namespace
}  // namespace planegrip::kinematics
