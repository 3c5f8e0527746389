#include "planegrip/controller/controller.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

// Every allocation in this test binary is counted, to show the controller makes none after
// start-up.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace planegrip::controller {
namespace {

using link::MessageType;

// Hardware that records what it was told and reports what the test sets.
class FakeHardware : public Hardware {
 public:
  void SetJointTargets(const int16_t target[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) targets[j] = target[j];
    ++target_calls;
  }
  void SetBaseVelocity(int16_t forward_mm_s, int16_t yaw_mrad_s) override {
    forward = forward_mm_s, yaw = yaw_mrad_s;
  }
  void StartMove(const link::Move& m) override { moving = true, move = m, ++moves; }
  bool MoveActive() override { return moving; }
  void StopMove() override { moving = false, ++stops; }
  void ReadJoints(int16_t p[link::kJoints], int16_t e[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) p[j] = position[j], e[j] = effort[j];
  }
  void ReadOdometry(int32_t* x, int32_t* y, int32_t* yaw_urad) override {
    *x = 1, *y = 2, *yaw_urad = 3;
  }

  int16_t targets[link::kJoints] = {}, position[link::kJoints] = {}, effort[link::kJoints] = {};
  int16_t forward = 0, yaw = 0;
  bool moving = false;
  link::Move move;
  int moves = 0, stops = 0, target_calls = 0;
};

// The host's end, minimal: frames to send, and the controller's replies decoded.
struct Host {
  FakeHardware hw;
  Controller dut{&hw, DefaultControllerConfig()};
  link::FrameDecoder decoder{link::BodyLength};
  uint8_t seq = 0;
  std::vector<link::Ack> acks;
  std::vector<link::HelloAck> hellos;
  std::vector<link::Telemetry> telemetry;

  void Send(MessageType type, const uint8_t* body, size_t n, uint32_t now_ms,
            int seq_override = -1) {
    uint8_t frame[link::kMaxEncoded];
    const uint8_t s = seq_override >= 0 ? static_cast<uint8_t>(seq_override) : seq++;
    const size_t length =
        link::EncodeFrame(static_cast<uint8_t>(type), s, body, n, frame, sizeof frame);
    dut.Receive(frame, length, now_ms);
  }
  void Hello(uint32_t now) {
    uint8_t body[link::kMaxBody];
    Send(MessageType::kHello, body, link::Encode(link::Hello{}, body), now);
  }
  void Setpoint(const link::Setpoint& s, uint32_t now) {
    uint8_t body[link::kMaxBody];
    Send(MessageType::kSetpoint, body, link::Encode(s, body), now);
  }
  // One control cycle on the controller's side, and what it sent read back.
  void Cycle(uint32_t now) {
    dut.Tick(now);
    dut.QueueTelemetry(now);
    uint8_t out[256];
    link::Frame f;
    for (size_t n; (n = dut.Transmit(out, sizeof out)) > 0;) {
      for (size_t i = 0; i < n; ++i) {
        if (!decoder.Push(out[i], &f)) continue;
        if (f.type == static_cast<uint8_t>(MessageType::kAck)) {
          link::Ack a;
          if (link::Decode(f.body, f.body_length, &a)) acks.push_back(a);
        } else if (f.type == static_cast<uint8_t>(MessageType::kHelloAck)) {
          link::HelloAck h;
          if (link::Decode(f.body, f.body_length, &h)) hellos.push_back(h);
        } else if (f.type == static_cast<uint8_t>(MessageType::kTelemetry)) {
          link::Telemetry t;
          if (link::Decode(f.body, f.body_length, &t)) telemetry.push_back(t);
        }
      }
    }
  }
  void Connect(uint32_t now) {
    Hello(now);
    Send(MessageType::kArm, nullptr, 0, now);
    Cycle(now);
  }
};

TEST(Controller, HandshakesThenArmsAndAppliesSetpoints) {
  Host host;
  // ARM before HELLO is refused.
  host.Send(MessageType::kArm, nullptr, 0, 0);
  host.Cycle(0);
  ASSERT_EQ(host.acks.size(), 1u);
  EXPECT_EQ(host.acks[0].result, link::AckResult::kBadVersion);
  EXPECT_FALSE(host.dut.armed());
  host.Connect(10);
  ASSERT_EQ(host.hellos.size(), 1u);
  EXPECT_EQ(host.hellos[0].version, link::kProtocolVersion);
  EXPECT_EQ(host.hellos[0].watchdog_ms, 200u);
  ASSERT_EQ(host.acks.size(), 2u);
  EXPECT_EQ(host.acks[1].result, link::AckResult::kOk);
  EXPECT_EQ(host.acks[1].type, static_cast<uint8_t>(MessageType::kArm));
  EXPECT_TRUE(host.dut.armed());
  link::Setpoint s;
  s.joint_target[3] = 1234;
  s.joint_target[5] = 32000;  // beyond +pi: clamped, and reported
  s.forward_mm_s = 150;
  host.Setpoint(s, 20);
  host.Cycle(20);
  EXPECT_EQ(host.hw.targets[3], 1234);
  EXPECT_EQ(host.hw.targets[5], 31416);
  EXPECT_EQ(host.hw.forward, 150);
  const link::Telemetry& t = host.telemetry.back();
  EXPECT_TRUE(t.flags & link::kArmed);
  EXPECT_EQ(t.last_error, link::ErrorCode::kJointLimit);
  EXPECT_EQ(t.error_joint, 5);
  EXPECT_EQ(t.x_um, 1);
}

TEST(Controller, TheWatchdogStopsTheRobotAndOnlyTheHostReArmsIt) {
  Host host;
  host.Connect(0);
  for (int16_t& p : host.hw.position) p = 777;  // where the joints are when it trips
  link::Setpoint s;
  s.forward_mm_s = 200;
  s.joint_target[0] = 500;
  host.Setpoint(s, 10);
  host.Cycle(10);
  host.Cycle(200);  // 190 ms without a frame: still running
  EXPECT_TRUE(host.dut.armed());
  EXPECT_EQ(host.hw.forward, 200);
  host.Cycle(211);  // 201 ms: tripped
  EXPECT_TRUE(host.dut.watchdog_tripped());
  EXPECT_FALSE(host.dut.armed());
  EXPECT_EQ(host.hw.forward, 0);
  EXPECT_EQ(host.hw.targets[0], 777);  // held where it was
  EXPECT_EQ(host.dut.trip_time_ms() - host.dut.last_valid_frame_ms(), 201u);
  const link::Telemetry& t = host.telemetry.back();
  EXPECT_TRUE(t.flags & link::kWatchdogTripped);
  EXPECT_EQ(t.last_error, link::ErrorCode::kWatchdog);
  EXPECT_EQ(t.watchdog_trips, 1u);
  // Setpoints no longer move anything: the trip is latched.
  host.Setpoint(s, 220);
  host.Cycle(220);
  EXPECT_EQ(host.hw.forward, 0);
  EXPECT_EQ(host.hw.targets[0], 777);
  EXPECT_EQ(host.telemetry.back().last_error, link::ErrorCode::kNotArmed);
  // ARM re-arms it.
  host.Send(MessageType::kArm, nullptr, 0, 230);
  host.Setpoint(s, 230);
  host.Cycle(230);
  EXPECT_TRUE(host.dut.armed());
  EXPECT_FALSE(host.dut.watchdog_tripped());
  EXPECT_EQ(host.hw.forward, 200);
}

TEST(Controller, StopIsLatchedAndARetransmittedCommandActsOnce) {
  Host host;
  host.Connect(0);
  uint8_t body[link::kMaxBody];
  link::Move m;
  m.move_id = 4;
  m.distance_um = 100000;
  host.Send(MessageType::kMove, body, link::Encode(m, body), 5, 100);
  host.Send(MessageType::kMove, body, link::Encode(m, body), 6, 100);  // the same, again
  host.Cycle(6);
  EXPECT_EQ(host.hw.moves, 1);
  ASSERT_EQ(host.acks.size(), 3u);  // ARM, MOVE and MOVE again
  EXPECT_EQ(host.acks[2].seq, 100);
  EXPECT_TRUE(host.telemetry.back().flags & link::kMoving);
  host.hw.moving = false;  // the base arrived
  host.Cycle(50);
  EXPECT_EQ(host.telemetry.back().move_done, 4);
  EXPECT_FALSE(host.telemetry.back().flags & link::kMoving);
  host.Send(MessageType::kStop, nullptr, 0, 60);
  host.Cycle(60);
  EXPECT_TRUE(host.dut.stopped());
  EXPECT_TRUE(host.telemetry.back().flags & link::kStopped);
  // A move while stopped is refused.
  host.Send(MessageType::kMove, body, link::Encode(m, body), 70);
  host.Cycle(70);
  EXPECT_EQ(host.acks.back().result, link::AckResult::kRejected);
  EXPECT_EQ(host.hw.moves, 1);
}

TEST(Controller, AJointOverItsEffortLimitIsHeldAndReported) {
  Host host;
  host.Connect(0);
  host.hw.effort[2] = 25000;  // 25 N m against a 20 N m limit
  host.hw.position[2] = 4321;
  link::Setpoint s;
  s.joint_target[2] = 9000;
  host.Setpoint(s, 10);
  host.Cycle(10);
  host.Setpoint(s, 120);
  host.Cycle(120);  // over for 110 ms
  EXPECT_EQ(host.hw.targets[2], 4321);
  EXPECT_EQ(host.telemetry.back().last_error, link::ErrorCode::kOverCurrent);
  EXPECT_EQ(host.telemetry.back().error_joint, 2);
  host.Setpoint(s, 130);
  host.Cycle(130);
  EXPECT_EQ(host.hw.targets[2], 4321);  // held until re-armed
}

TEST(Controller, AllocatesNothingOnceRunning) {
  Host host;
  host.Connect(0);
  link::Setpoint s;
  host.Setpoint(s, 1);
  host.Cycle(1);
  std::vector<uint8_t> noise(5000);
  for (size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<uint8_t>(i * 37);
  const long before = g_allocations.load();
  uint8_t out[512];
  for (uint32_t t = 2; t < 2000; ++t) {
    uint8_t body[link::kMaxBody], frame[link::kMaxEncoded];
    const size_t n = link::Encode(s, body);
    const size_t length =
        link::EncodeFrame(0x10, static_cast<uint8_t>(t), body, n, frame, sizeof frame);
    host.dut.Receive(frame, length, t);
    if (t % 100 == 0) host.dut.Receive(noise.data(), noise.size(), t);
    host.dut.Tick(t);
    host.dut.QueueTelemetry(t);
    while (host.dut.Transmit(out, sizeof out) > 0) {
    }
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_GT(host.dut.counters().dropped(), 0u);
}

}  // namespace
}  // namespace planegrip::controller
