// LinkRobot on a port of the test's own (hw::BytePort): no pty, no socket, no thread but the
// robot's. A controller that never answers, and one whose line goes dead, each end in a named
// lost link within the link's bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "planegrip/hw/link_robot.hpp"
#include "planegrip/io/robot_loader.hpp"

namespace planegrip::hw {
namespace {

// Takes every byte written and never answers; or, `gone`, says the other end has gone.
class SilentPort : public BytePort {
 public:
  SilentPort(std::atomic<size_t>* written, bool gone) : written_(written), gone_(gone) {}
  long Read(uint8_t*, size_t, int timeout_ms) override {
    if (gone_) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 5)));
    return 0;
  }
  bool Write(const uint8_t*, size_t n) override {
    *written_ += n;
    return !gone_;
  }

 private:
  std::atomic<size_t>* written_;
  const bool gone_;
};

kinematics::RobotModel Model() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

TEST(LinkRobotOnAPort, AControllerThatNeverAnswersIsALostLinkAfterItsRetries) {
  std::atomic<size_t> written{0};
  LinkConfig config;
  config.retry_ms = 10;
  config.retries = 3;
  LinkRobot robot(std::make_unique<SilentPort>(&written, false), {}, Model(), config);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(robot.Connect());
  // A bound, not a timing goal: the retries take 40 ms, the loss timeout 250 ms.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_EQ(robot.StopReason(), robot::RobotStop::kLinkLost);
  EXPECT_NE(robot.StopMessage().find("link lost"), std::string::npos) << robot.StopMessage();
  EXPECT_GT(written.load(), 0u);  // HELLO was sent, and sent again
  EXPECT_FALSE(robot.Cycle());    // and nothing goes on
}

TEST(LinkRobotOnAPort, ALineThatGoesDeadIsALostLinkNamedSo) {
  std::atomic<size_t> written{0};
  LinkRobot robot(std::make_unique<SilentPort>(&written, true), {}, Model());
  EXPECT_FALSE(robot.Connect());
  EXPECT_EQ(robot.StopReason(), robot::RobotStop::kLinkLost);
  EXPECT_NE(robot.StopMessage().find("closed"), std::string::npos) << robot.StopMessage();
}

}  // namespace
}  // namespace planegrip::hw
