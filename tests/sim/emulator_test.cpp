// The controller emulator's base during a move: odometry advances cycle by cycle, and a STOP
// or a newer MOVE part-way leaves the base where it had got to (in odometry and in truth),
// not at the end the simulator reached in one step.
#include "planegrip/sim/emulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "planegrip/link/frame.hpp"
#include "planegrip/link/messages.hpp"
#include "support/paper_setup.hpp"

namespace planegrip::sim {
namespace {

using link::MessageType;

// A minimal host: frames in, one control period per Step, the latest telemetry out.
class Host {
 public:
  Host() {
    const testing::PaperSetup paper;
    const io::SceneSettings& s = paper.settings;
    start = s.scene.robot_start;
    emulator = std::make_unique<Emulator>(s.scene, paper.model, paper.sensor.camera, s.noise,
                                          s.slip, s.physics, LinkFaults{});
    const kinematics::ArmPosture stowed = kinematics::StowedPosture();
    for (int k = 0; k < link::kJoints; ++k) {
      setpoint.joint_target[k] = static_cast<int16_t>(std::lround(stowed.left[k % 4] * 1e4));
    }
  }
  void Command(MessageType type, const uint8_t* body, size_t n) {
    Queue(type, command_seq_++, body, n);
  }
  void Move(uint8_t id, double distance_m) {
    link::Move m;
    m.move_id = id, m.distance_um = static_cast<int32_t>(std::lround(distance_m * 1e6));
    m.speed_mm_s = 200, m.turn_mrad_s = 500;
    uint8_t body[link::kMaxBody];
    Command(MessageType::kMove, body, link::Encode(m, body));
  }
  // `seconds` of control periods, a SETPOINT in each (the heartbeat).
  void Run(double seconds) {
    const double period = emulator->control_period_s();
    for (double t = 0.0; t < seconds - 1e-9; t += period) {
      uint8_t body[link::kMaxBody];
      Queue(MessageType::kSetpoint, setpoint_seq_++, body, link::Encode(setpoint, body));
      std::vector<uint8_t> out;
      emulator->Step(in_.data(), in_.size(), now_s, &out);
      in_.clear();
      now_s += period;
      link::Frame f;
      for (uint8_t b : out) {
        if (!decoder_.Push(b, &f) || f.type != static_cast<uint8_t>(MessageType::kTelemetry)) {
          continue;
        }
        link::Decode(f.body, f.body_length, &telemetry);
      }
    }
  }
  double X() const { return telemetry.x_um * 1e-6; }
  // How far the robot truly is from its start.
  double TrueTravel() const {
    return (emulator->Truth().final_truth.position_m - start.position_m).norm();
  }

  std::unique_ptr<Emulator> emulator;
  link::Setpoint setpoint;
  link::Telemetry telemetry;
  Pose2 start;
  double now_s = 0.0;

 private:
  void Queue(MessageType type, uint8_t seq, const uint8_t* body, size_t n) {
    uint8_t frame[link::kMaxEncoded];
    const size_t length =
        link::EncodeFrame(static_cast<uint8_t>(type), seq, body, n, frame, sizeof frame);
    in_.insert(in_.end(), frame, frame + length);
  }
  std::vector<uint8_t> in_;
  uint8_t command_seq_ = 0, setpoint_seq_ = 0;
  link::FrameDecoder decoder_{link::BodyLength};
};

Host& Connected(Host& host) {
  uint8_t body[link::kMaxBody];
  host.Command(MessageType::kHello, body, link::Encode(link::Hello{}, body));
  host.Run(0.05);
  host.Command(MessageType::kArm, body, 0);
  host.Run(0.05);
  EXPECT_TRUE(host.telemetry.flags & link::kArmed);
  return host;
}

TEST(Emulator, AMoveAdvancesCycleByCycleToItsEnd) {
  Host host;
  Connected(host);
  host.Move(1, 1.0);  // 1 m at 0.2 m/s: 5 s
  host.Run(1.0);
  EXPECT_NEAR(host.X(), 0.2, 0.03);
  EXPECT_TRUE(host.telemetry.flags & link::kMoving);
  host.Run(5.0);
  EXPECT_NEAR(host.X(), 1.0, 0.01);
  EXPECT_FALSE(host.telemetry.flags & link::kMoving);
  EXPECT_EQ(host.telemetry.move_done, 1);
  EXPECT_NEAR(host.TrueTravel(), 1.0, 0.1);  // the slip's share
}

TEST(Emulator, AStopPartWayLeavesTheBaseWhereItHadGot) {
  Host host;
  Connected(host);
  host.Move(1, 1.0);
  host.Run(1.0);
  const double at_stop = host.X();
  uint8_t body[link::kMaxBody];
  host.Command(MessageType::kStop, body, 0);
  host.Run(2.0);
  EXPECT_NEAR(host.X(), at_stop, 0.005);  // odometry stays where it was
  EXPECT_NEAR(host.X(), 0.2, 0.03);
  EXPECT_FALSE(host.telemetry.flags & link::kMoving);
  EXPECT_TRUE(host.telemetry.flags & link::kStopped);
  EXPECT_EQ(host.telemetry.move_done, 1);     // the stopped move has ended
  EXPECT_NEAR(host.TrueTravel(), 0.2, 0.05);  // and so has the base, truly: not 1 m on
  EXPECT_TRUE(host.emulator->Truth().emergency_stopped);
}

TEST(Emulator, ANewerMovePartWayStartsFromWhereTheBaseHadGot) {
  Host host;
  Connected(host);
  host.Move(1, 1.0);
  host.Run(1.0);
  host.Move(2, 0.1);
  host.Run(2.0);
  EXPECT_NEAR(host.X(), 0.3, 0.03);
  EXPECT_EQ(host.telemetry.move_done, 2);
  EXPECT_NEAR(host.TrueTravel(), 0.3, 0.06);
}

}  // namespace
}  // namespace planegrip::sim
