#include "planegrip/controller/controller.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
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
  uint8_t seq = 0;          // streamed frames (SETPOINT)
  uint8_t command_seq = 0;  // acknowledged commands: their own counter (protocol version 2)
  std::vector<link::Ack> acks;
  std::vector<link::HelloAck> hellos;
  std::vector<link::Telemetry> telemetry;

  void Send(MessageType type, const uint8_t* body, size_t n, uint32_t now_ms,
            int seq_override = -1) {
    uint8_t frame[link::kMaxEncoded];
    uint8_t& counter = type == MessageType::kSetpoint ? seq : command_seq;
    const uint8_t s = seq_override >= 0 ? static_cast<uint8_t>(seq_override) : counter++;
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
  void SendMove(const link::Move& m, uint32_t now, int seq_override = -1) {
    uint8_t body[link::kMaxBody];
    Send(MessageType::kMove, body, link::Encode(m, body), now, seq_override);
  }
  // Setpoint and cycle every 10 ms from `from` to `to` (both included).
  void Drive(const link::Setpoint& s, uint32_t from, uint32_t to) {
    for (uint32_t t = from; t <= to; t += 10) {
      Setpoint(s, t);
      Cycle(t);
    }
  }
};

// A move the default limits allow: 0.1 m at 200 mm/s, turns of 0.5 rad at 500 mrad/s.
link::Move GoodMove(uint8_t id) {
  link::Move m;
  m.move_id = id;
  m.first_turn_urad = 500000;
  m.distance_um = 100000;
  m.last_turn_urad = -500000;
  m.speed_mm_s = 200;
  m.turn_mrad_s = 500;
  return m;
}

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
  EXPECT_EQ(host.hellos[0].hello_seq, 1);  // HELLO's seq (after the refused ARM's 0), echoed
  link::Setpoint s;
  s.joint_target[3] = 1234;
  s.joint_target[5] = 32000;  // beyond +pi: clamped, and reported
  s.forward_mm_s = 150;
  host.Drive(s, 20, 200);  // the tracks reach 150 mm/s at 1 m/s^2: 150 ms
  EXPECT_EQ(host.hw.targets[3], 1234);
  EXPECT_EQ(host.hw.targets[5], 31416);
  EXPECT_EQ(host.hw.forward, 150);
  const link::Telemetry& t = host.telemetry.back();
  EXPECT_TRUE(t.flags & link::kArmed);
  EXPECT_EQ(t.last_error, link::ErrorCode::kJointLimit);
  EXPECT_EQ(t.error_joint, 5);
  EXPECT_EQ(t.x_um, 1);
}

// What a stop holds the joints at: where they are until a SETPOINT has set targets (no joint
// swings to 0 at a HELLO after power-up), then the last targets (a STOP while the hands
// squeeze an object keeps the squeeze: the fingers stand short of their targets).
TEST(Controller, AStopHoldsTheLastTargetsOrWhereTheJointsAreBeforeAny) {
  Host host;
  for (int16_t& p : host.hw.position) p = 1234;
  host.Connect(0);  // HELLO and ARM hold: nothing set yet
  for (int j = 0; j < link::kJoints; ++j) EXPECT_EQ(host.hw.targets[j], 1234) << j;
  link::Setpoint squeeze;
  for (int j = 0; j < link::kJoints; ++j) squeeze.joint_target[j] = 2000;  // past the contact
  host.Drive(squeeze, 10, 50);
  for (int16_t& p : host.hw.position) p = 1800;  // the fingers stopped by the object
  host.Send(MessageType::kStop, nullptr, 0, 60);
  host.Cycle(60);
  EXPECT_TRUE(host.dut.stopped());
  for (int j = 0; j < link::kJoints; ++j) EXPECT_EQ(host.hw.targets[j], 2000) << j;
  host.Send(MessageType::kArm, nullptr, 0, 70);  // ARM holds too: still the targets
  host.Cycle(70);
  for (int j = 0; j < link::kJoints; ++j) EXPECT_EQ(host.hw.targets[j], 2000) << j;
}

TEST(Controller, TheWatchdogStopsTheRobotAndOnlyTheHostReArmsIt) {
  Host host;
  host.Connect(0);
  for (int16_t& p : host.hw.position) p = 777;  // where the joints are when it trips
  link::Setpoint s;
  s.forward_mm_s = 200;
  s.joint_target[0] = 500;
  host.Drive(s, 10, 300);
  EXPECT_EQ(host.hw.forward, 200);
  host.telemetry.clear();
  for (uint32_t t = 310; t < 500; t += 10) host.Cycle(t);
  host.Cycle(500);  // 200 ms without a frame: still running
  EXPECT_TRUE(host.dut.armed());
  EXPECT_EQ(host.hw.forward, 200);
  host.Cycle(501);  // 201 ms: tripped
  EXPECT_TRUE(host.dut.watchdog_tripped());
  EXPECT_FALSE(host.dut.armed());
  EXPECT_EQ(host.hw.forward, 0);
  // Held at its last target, not where it is: a squeezing hand keeps its grip.
  EXPECT_EQ(host.hw.targets[0], 500);
  EXPECT_EQ(host.hw.targets[1], 0);  // the setpoint's too
  EXPECT_EQ(host.dut.trip_time_ms() - host.dut.last_valid_frame_ms(), 201u);
  const link::Telemetry& t = host.telemetry.back();
  EXPECT_TRUE(t.flags & link::kWatchdogTripped);
  EXPECT_EQ(t.last_error, link::ErrorCode::kWatchdog);
  EXPECT_EQ(t.watchdog_trips, 1u);
  // Setpoints no longer move anything: the trip is latched.
  s.joint_target[0] = 900;
  host.Setpoint(s, 520);
  host.Cycle(520);
  EXPECT_EQ(host.hw.forward, 0);
  EXPECT_EQ(host.hw.targets[0], 500);  // still the held target, not the ignored setpoint's
  EXPECT_EQ(host.telemetry.back().last_error, link::ErrorCode::kNotArmed);
  // ARM re-arms it, and the tracks ramp up again from rest.
  host.Send(MessageType::kArm, nullptr, 0, 530);
  host.Drive(s, 530, 540);
  EXPECT_TRUE(host.dut.armed());
  EXPECT_FALSE(host.dut.watchdog_tripped());
  EXPECT_GT(host.hw.forward, 0);
  EXPECT_LT(host.hw.forward, 200);
  host.Drive(s, 550, 800);
  EXPECT_EQ(host.hw.forward, 200);
}

// The watchdog counts with the millisecond clock's unsigned difference, so it is the same
// across the clock's wrap at 2^32 ms (49.7 days).
TEST(Controller, TheWatchdogTripsOnTimeAcrossTheClocksWrap) {
  Host host;
  const uint32_t start = 0xFFFFFF00u;  // 256 ms before the wrap
  host.Connect(start);
  link::Setpoint s;
  host.Setpoint(s, start + 100);
  host.Cycle(start + 100);
  host.Cycle(start + 300);  // 200 ms later, 44 ms past the wrap: still armed
  EXPECT_TRUE(host.dut.armed());
  EXPECT_FALSE(host.dut.watchdog_tripped());
  host.Cycle(start + 301);
  EXPECT_TRUE(host.dut.watchdog_tripped());
  EXPECT_EQ(host.dut.trip_time_ms() - host.dut.last_valid_frame_ms(), 201u);
}

TEST(Controller, StopIsLatchedAndARetransmittedCommandActsOnce) {
  Host host;
  host.Connect(0);
  uint8_t body[link::kMaxBody];
  link::Move m = GoodMove(4);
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

// Protocol version 1 numbered commands and setpoints with one counter, so a new MOVE could land
// on the last acknowledged MOVE's seq 256 frames later and be taken as its resend: ACKed, never
// run. A command is a resend only when both its seq and its type are the last acknowledged
// one's; the host's command counter (+1 per new command) never repeats the last seq.
TEST(Controller, ANewCommandIsActedOnWhateverCameBetween) {
  Host host;
  host.Connect(0);                 // HELLO seq 0, ARM seq 1
  host.SendMove(GoodMove(1), 10);  // seq 2
  host.Cycle(10);
  EXPECT_EQ(host.hw.moves, 1);
  host.hw.moving = false;
  link::Setpoint s;
  host.Drive(s, 20, 20 + 10 * 256);  // 257 setpoints: their counter wraps past 2
  host.SendMove(GoodMove(2), 3000);  // seq 3: new
  host.Cycle(3000);
  EXPECT_EQ(host.hw.moves, 2);
  EXPECT_EQ(host.hw.move.move_id, 2);
  // The same seq as the last acknowledged command but another type: a new command.
  host.hw.moving = false;
  host.Cycle(3010);
  host.Send(MessageType::kStop, nullptr, 0, 3020, /*seq_override=*/3);
  host.Cycle(3020);
  EXPECT_TRUE(host.dut.stopped());
  // The same seq and type: a resend, acknowledged again with the same result and not acted on.
  const int stops = host.hw.stops;
  host.Send(MessageType::kStop, nullptr, 0, 3030, /*seq_override=*/3);
  host.Cycle(3030);
  EXPECT_EQ(host.hw.stops, stops);
  EXPECT_EQ(host.acks.back().seq, 3);
  EXPECT_EQ(host.acks.back().result, link::AckResult::kOk);
}

// A second host (a new `mission --link`, the console's preview and then its mission) starts
// its counter again: HELLO makes the controller forget the last connection's commands, and
// stops and disarms the robot until the new host arms it.
TEST(Controller, HelloStartsAConnectionAfresh) {
  Host host;
  host.Connect(0);  // the first host: HELLO seq 0, ARM seq 1
  ASSERT_TRUE(host.dut.armed());
  // The second host, on the same controller, numbers from the start again: HELLO seq 0, then
  // ARM seq 1, the seq and type of the last command acknowledged.
  host.command_seq = 0;
  host.Hello(20);
  host.Cycle(20);
  EXPECT_FALSE(host.dut.armed());  // nothing moves until the new host arms
  host.Send(MessageType::kArm, nullptr, 0, 30);
  host.Cycle(30);
  EXPECT_TRUE(host.dut.armed());  // acted on, not taken for the first host's resend
  host.SendMove(GoodMove(8), 40);
  host.Cycle(40);
  EXPECT_EQ(host.hw.moves, 1);
  // A HELLO while a move runs stops it.
  host.command_seq = 0;
  host.Hello(50);
  host.Cycle(50);
  EXPECT_FALSE(host.hw.moving);
  EXPECT_EQ(host.telemetry.back().move_done, 8);
  ASSERT_EQ(host.hellos.size(), 3u);
  EXPECT_EQ(host.hellos[2].hello_seq, 0);
}

// Each of a MOVE's fields at the limits, and just beyond them.
TEST(Controller, AMoveBeyondTheLimitsIsRefusedAndNeverStarted) {
  const ControllerConfig c = DefaultControllerConfig();
  struct Case {
    const char* what;
    void (*change)(link::Move*, const ControllerConfig&, int beyond);
  };
  const Case cases[] = {
      {"distance", [](link::Move* m, const ControllerConfig& c,
                      int b) { m->distance_um = c.max_move_distance_um + b; }},
      {"distance back", [](link::Move* m, const ControllerConfig& c,
                           int b) { m->distance_um = -c.max_move_distance_um - b; }},
      {"first turn", [](link::Move* m, const ControllerConfig& c,
                        int b) { m->first_turn_urad = c.max_move_turn_urad + b; }},
      {"last turn", [](link::Move* m, const ControllerConfig& c,
                       int b) { m->last_turn_urad = -c.max_move_turn_urad - b; }},
      {"speed", [](link::Move* m, const ControllerConfig& c,
                   int b) { m->speed_mm_s = static_cast<uint16_t>(c.max_forward_mm_s + b); }},
      {"turn rate", [](link::Move* m, const ControllerConfig& c,
                       int b) { m->turn_mrad_s = static_cast<uint16_t>(c.max_yaw_mrad_s + b); }},
      // 1 mm at 1 mm/s, and 1 mrad at 1 mrad/s, are allowed; a speed of 0 never ends.
      {"speed 0",
       [](link::Move* m, const ControllerConfig&, int b) {
         m->speed_mm_s = static_cast<uint16_t>(1 - b);
         m->distance_um = 1000;
       }},
      {"turn rate 0",
       [](link::Move* m, const ControllerConfig&, int b) {
         m->turn_mrad_s = static_cast<uint16_t>(1 - b);
         m->first_turn_urad = 1000;
         m->last_turn_urad = 0;
       }},
  };
  for (const Case& k : cases) {
    for (int beyond : {0, 1}) {
      Host host;
      host.Connect(0);
      link::Move m = GoodMove(1);
      m.speed_mm_s = c.max_forward_mm_s;  // so that the longest drive fits max_move_ms
      m.turn_mrad_s = c.max_yaw_mrad_s;
      k.change(&m, c, beyond);
      host.SendMove(m, 10);
      host.Cycle(10);
      ASSERT_EQ(host.acks.size(), 2u) << k.what;
      EXPECT_EQ(host.acks[1].result, beyond ? link::AckResult::kOutOfRange : link::AckResult::kOk)
          << k.what << (beyond ? " just beyond" : " at") << " the limit";
      EXPECT_EQ(host.hw.moves, beyond ? 0 : 1) << k.what;
      if (beyond) {
        EXPECT_EQ(host.telemetry.back().last_error, link::ErrorCode::kOutOfRange);
      }
    }
  }
  // The planned duration: 5 m at 80 mm/s is 62.5 s, over the 60 s allowed.
  Host host;
  host.Connect(0);
  link::Move slow = GoodMove(1);
  slow.distance_um = 5000000;
  slow.speed_mm_s = 80;
  host.SendMove(slow, 10);
  host.Cycle(10);
  EXPECT_EQ(host.acks.back().result, link::AckResult::kOutOfRange);
  slow.speed_mm_s = 90;  // 55.6 s and 2 s of turns: allowed
  host.SendMove(slow, 20);
  host.Cycle(20);
  EXPECT_EQ(host.acks.back().result, link::AckResult::kOk);
}

// Every MOVE field at its extremes (INT32_MIN among them, whose magnitude an int cannot
// hold): refused or within the limits, never started beyond them. UBSan checks the
// arithmetic (controller_ubsan_test).
TEST(Controller, EveryMoveFieldAtItsExtremesIsHandled) {
  const ControllerConfig c = DefaultControllerConfig();
  const int32_t values[] = {INT32_MIN, -c.max_move_distance_um - 1, -1,       0,
                            1,         c.max_move_turn_urad,        INT32_MAX};
  const uint16_t speeds[] = {0, 1, 500, 65535};
  int started = 0, refused = 0;
  for (int32_t a : values) {
    for (int32_t d : values) {
      for (uint16_t v : speeds) {
        Host host;
        host.Connect(0);
        link::Move m;
        m.move_id = 1;
        m.first_turn_urad = a;
        m.last_turn_urad = d;
        m.distance_um = d;
        m.speed_mm_s = v;
        m.turn_mrad_s = v;
        host.SendMove(m, 10);
        host.Cycle(10);
        if (host.hw.moves == 1) {
          ++started;
          EXPECT_LE(std::abs(static_cast<int64_t>(host.hw.move.distance_um)),
                    c.max_move_distance_um);
          EXPECT_LE(std::abs(static_cast<int64_t>(host.hw.move.first_turn_urad)),
                    c.max_move_turn_urad);
          EXPECT_GE(host.hw.move.speed_mm_s, 1);
          EXPECT_LE(host.hw.move.speed_mm_s, c.max_forward_mm_s);
        } else {
          ++refused;
          EXPECT_EQ(host.acks.back().result, link::AckResult::kOutOfRange);
        }
      }
    }
  }
  EXPECT_GT(started, 0);
  EXPECT_GT(refused, 0);
}

// A SETPOINT's velocity beyond the limits is clamped and reported; the tracks reach what it
// asks at the acceleration limit; STOP and the watchdog stop them at once.
TEST(Controller, TheBaseVelocityIsClampedAndRampedButStopsAtOnce) {
  const ControllerConfig c = DefaultControllerConfig();
  Host host;
  host.Connect(0);
  link::Setpoint s;
  s.forward_mm_s = INT16_MAX;
  s.yaw_mrad_s = INT16_MIN;
  host.Drive(s, 10, 10);  // 10 ms after the last cycle (Connect's)
  EXPECT_EQ(host.hw.forward, static_cast<int>(c.max_forward_accel_mm_s2 / 100));
  EXPECT_EQ(host.hw.yaw, -static_cast<int>(c.max_yaw_accel_mrad_s2 / 100));
  EXPECT_EQ(host.telemetry.back().last_error, link::ErrorCode::kSpeedLimit);
  host.Drive(s, 30, 1500);
  EXPECT_EQ(host.hw.forward, c.max_forward_mm_s);
  EXPECT_EQ(host.hw.yaw, -c.max_yaw_mrad_s);
  // Slowing down is ramped too.
  s.forward_mm_s = 0;
  s.yaw_mrad_s = 0;
  host.Drive(s, 1510, 1510);
  EXPECT_EQ(host.hw.forward,
            c.max_forward_mm_s - static_cast<int>(c.max_forward_accel_mm_s2 / 100));
  // After a stall (no Tick, nothing read, for 2 s) the tracks change by at most 100 ms of
  // acceleration.
  host.Drive(s, 1520, 2200);
  ASSERT_EQ(host.hw.forward, 0);
  s.forward_mm_s = 400;
  host.Setpoint(s, 4200);  // the frames that came in the stall, read as it ends
  host.Cycle(4200);
  EXPECT_EQ(host.hw.forward, static_cast<int>(c.max_forward_accel_mm_s2 / 10));
  s.forward_mm_s = 0;
  host.Drive(s, 4210, 4600);
  // A move that STOP ends is reported done.
  host.SendMove(GoodMove(9), 4605);
  host.Cycle(4605);
  ASSERT_TRUE(host.telemetry.back().flags & link::kMoving);
  // STOP: at once.
  host.Send(MessageType::kStop, nullptr, 0, 4610);
  host.Cycle(4610);
  EXPECT_EQ(host.hw.forward, 0);
  EXPECT_EQ(host.hw.yaw, 0);
  EXPECT_FALSE(host.telemetry.back().flags & link::kMoving);
  EXPECT_EQ(host.telemetry.back().move_done, 9);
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
