#include "planegrip/io/robot_loader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "planegrip/core/error.hpp"
#include "support/errors.hpp"
#include "support/temp_dir.hpp"

namespace planegrip::io {
namespace {

const std::string kUrdf =
    std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf";

std::string Text() {
  std::ifstream in(kUrdf);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(LoadRobotModel, ReadsThePapersRobot) {
  const kinematics::RobotModel dut = LoadRobotModel(kUrdf);
  EXPECT_TRUE(dut.body_size_m.isApprox(Eigen::Vector3d(0.390, 0.420, 0.170)));
  ASSERT_EQ(dut.legs.size(), 4u);
  const auto& left = dut.legs[dut.left_hand];
  EXPECT_TRUE(left.has_hand);
  EXPECT_GT(left.p_BH.y(), 0.0);
  EXPECT_TRUE(left.p_BH.isApprox(Eigen::Vector3d(0.15, 0.26, 0.195)));
  EXPECT_NEAR(left.upper_arm_m, 0.120, 1e-12);
  EXPECT_NEAR(left.forearm_m, 0.120, 1e-12);
  EXPECT_NEAR(left.hand_m, 0.100, 1e-12);
  EXPECT_LT(dut.legs[dut.right_hand].p_BH.y(), 0.0);
  const kinematics::SensorMount mount = kinematics::SensorMountOf(dut);
  EXPECT_NEAR(mount.forward_m, 0.170, 1e-9);
  EXPECT_NEAR(mount.height_m, 0.163, 1e-9);
  EXPECT_NEAR(mount.pitch_rad, 10 * M_PI / 180, 1e-6);
  // The optical frame: Z along the pitched axis, X to the robot's right.
  EXPECT_NEAR(dut.X_BC.linear().col(0).y(), -1.0, 1e-9);
}

TEST(LoadRobotModel, RejectsRobotsItCannotModelByName) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    return testing::InputErrorOf([&] { LoadRobotModel(dir.Write("r.urdf", text)); });
  };
  // A hand leg whose wrist yaw is fixed: three actuated joints.
  std::string three = std::regex_replace(
      Text(), std::regex("(name=\"fl_wrist_yaw\" type=)\"revolute\""), "$1\"fixed\"");
  EXPECT_NE(error(three).find("leg 'fl'"), std::string::npos);
  EXPECT_NE(error(three).find("3 actuated joints"), std::string::npos);
  std::string tilted = std::regex_replace(
      Text(), std::regex("(<joint name=\"fr_hip_yaw\"[^]*?<axis xyz=)\"0 0 1\""), "$1\"1 0 0\"");
  EXPECT_NE(error(tilted).find("leg 'fr'"), std::string::npos);
  EXPECT_NE(error(std::regex_replace(Text(), std::regex("depth_camera_optical"), "cam"))
                .find("depth_camera_optical"),
            std::string::npos);
  EXPECT_NE(
      error(std::regex_replace(Text(), std::regex("fr_hand_tip"), "fr_tip")).find("exactly two"),
      std::string::npos);
  EXPECT_NE(error("<robot name='x'><link name='a'/></robot>").find("base_link"), std::string::npos);
  EXPECT_NE(error("this is not xml").find("not a valid URDF"), std::string::npos);
  // Without its mimic the levelling joint is a fifth actuated joint.
  EXPECT_NE(
      error(std::regex_replace(Text(), std::regex("<mimic joint=\"fl_elbow_pitch\"[^>]*/>"), ""))
          .find("more than four actuated joints"),
      std::string::npos);
  // A mimic that does not undo the elbow leaves the wrist tilted.
  EXPECT_NE(error(std::regex_replace(
                      Text(), std::regex("(<mimic joint=\"fr_elbow_pitch\" multiplier=)\"-1\""),
                      "$1\"-0.5\""))
                .find("not kept level"),
            std::string::npos);
}

// What urdfdom accepts but a robot cannot be: each named, with its joint or link.
TEST(LoadRobotModel, RejectsWhatIsNotATreeOrNotPhysical) {
  testing::TempDir dir;
  const auto error = [&](const std::string& text) {
    return testing::InputErrorOf([&] { LoadRobotModel(dir.Write("r.urdf", text)); });
  };
  const auto with = [](const std::string& pattern, const std::string& replacement) {
    const std::string text = std::regex_replace(Text(), std::regex(pattern), replacement,
                                                std::regex_constants::format_first_only);
    EXPECT_NE(text, Text()) << pattern;  // the pattern matched
    return text;
  };
  const std::string second_parent =
      "<joint name=\"again\" type=\"fixed\"><parent link=\"left_track\"/>"
      "<child link=\"body\"/></joint></robot>";
  // Two links that hold each other, off the tree: urdfdom finds base_link the only root.
  const std::string loop =
      "<link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
      "<joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>"
      "</robot>";
  const struct {
    std::string text, expected;
  } cases[] = {
      {with("</robot>", second_parent),
       "link 'body' has two parents (joints 'again' and 'body_mount')"},
      {with("</robot>", loop), "is its own ancestor"},
      {with("lower=\"-([0-9.]+)\" upper=\"([0-9.]+)\"", "lower=\"$2\" upper=\"-$1\""),
       "limit lower 1.570800 must be below upper -1.570800"},
      // urdfdom itself refuses numbers it cannot read, NaN and infinity among them.
      {with("lower=\"-[0-9.]+\"", "lower=\"nan\""), "not a valid URDF"},
      {with("effort=\"20\"", "effort=\"-1\""), "effort and velocity limits"},
      {with("<collision><geometry><box size=\"0.390 0.420 0.170\"/>",
            "<collision><geometry><box size=\"0.390 -0.420 0.170\"/>"),
       "link 'body': a collision box's size must be in (0, 100) m"},
      {with("<origin xyz=\"0 0 0.110\"", "<origin xyz=\"0 0 nan\""), "not a valid URDF"},
  };
  for (const auto& c : cases) {
    const std::string message = error(c.text);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.expected << ": " << message;
    EXPECT_NE(message.find("r.urdf"), std::string::npos) << c.expected << ": " << message;
  }
  EXPECT_NE(
      testing::InputErrorOf([&] { LoadRobotModel(dir.path().string()); }).find("is a directory"),
      std::string::npos);
}

}  // namespace
}  // namespace planegrip::io
