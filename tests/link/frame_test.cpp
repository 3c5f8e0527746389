#include "planegrip/link/frame.hpp"

#include <gtest/gtest.h>

#include <functional>

#include <cstring>
#include <random>
#include <vector>

#include "planegrip/link/messages.hpp"

namespace planegrip::link {
namespace {

std::vector<uint8_t> Frame(uint8_t type, uint8_t seq, const uint8_t* body, size_t n) {
  std::vector<uint8_t> out(kMaxEncoded);
  out.resize(EncodeFrame(type, seq, body, n, out.data(), out.size()));
  return out;
}

// Feeds bytes to the decoder; returns the frames it completed, as (type, seq, body).
struct Decoded {
  uint8_t type, seq;
  std::vector<uint8_t> body;
  bool operator==(const Decoded& o) const {
    return type == o.type && seq == o.seq && body == o.body;
  }
};
std::vector<Decoded> Feed(FrameDecoder* dut, const std::vector<uint8_t>& bytes) {
  std::vector<Decoded> frames;
  link::Frame f;
  for (uint8_t b : bytes) {
    if (dut->Push(b, &f)) frames.push_back({f.type, f.seq, {f.body, f.body + f.body_length}});
  }
  return frames;
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  const char* text = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(text), 9), 0xCBF43926u);
  EXPECT_EQ(Crc32(nullptr, 0), 0u);
}

TEST(Cobs, RoundTripsAnyBytesWithoutAZeroOnTheWire) {
  std::mt19937 rng(1);
  for (size_t n : {1u, 2u, 253u, 254u, 255u, 256u, 508u, 600u}) {
    for (int kind = 0; kind < 3; ++kind) {
      std::vector<uint8_t> in(n);
      for (auto& b : in) b = kind == 0 ? 0 : kind == 1 ? 0xAB : static_cast<uint8_t>(rng() % 4);
      std::vector<uint8_t> enc(n + n / 254 + 1), dec(n);
      const size_t m = CobsEncode(in.data(), n, enc.data(), enc.size());
      ASSERT_GT(m, 0u);
      EXPECT_LE(m, n + n / 254 + 1);
      for (size_t i = 0; i < m; ++i) EXPECT_NE(enc[i], 0) << n << " " << kind;
      ASSERT_EQ(CobsDecode(enc.data(), m, dec.data(), dec.size()), n) << n << " " << kind;
      EXPECT_EQ(dec, in);
    }
  }
  // Not COBS: a zero inside, or a code that runs past the end.
  const uint8_t zero[] = {2, 0, 1}, past[] = {5, 1, 2};
  uint8_t out[8];
  EXPECT_EQ(CobsDecode(zero, 3, out, 8), 0u);
  EXPECT_EQ(CobsDecode(past, 3, out, 8), 0u);
  // Too small an output buffer is refused, not overrun.
  const uint8_t ok[] = {4, 1, 2, 3};
  EXPECT_EQ(CobsDecode(ok, 4, out, 2), 0u);
  EXPECT_EQ(CobsEncode(ok, 4, out, 4), 0u);
}

// Field-by-field equality of the messages (their memory holds padding).
bool Same(const Hello& a, const Hello& b) { return a.version == b.version; }
bool Same(const HelloAck& a, const HelloAck& b) {
  return a.version == b.version && a.joints == b.joints && a.watchdog_ms == b.watchdog_ms;
}
bool Same(const Move& a, const Move& b) {
  return a.move_id == b.move_id && a.first_turn_urad == b.first_turn_urad &&
         a.distance_um == b.distance_um && a.last_turn_urad == b.last_turn_urad &&
         a.speed_mm_s == b.speed_mm_s && a.turn_mrad_s == b.turn_mrad_s;
}
bool Same(const Setpoint& a, const Setpoint& b) {
  return std::memcmp(a.joint_target, b.joint_target, sizeof a.joint_target) == 0 &&
         a.forward_mm_s == b.forward_mm_s && a.yaw_mrad_s == b.yaw_mrad_s;
}
bool Same(const Ack& a, const Ack& b) {
  return a.seq == b.seq && a.type == b.type && a.result == b.result;
}
bool Same(const Telemetry& a, const Telemetry& b) {
  return a.time_ms == b.time_ms && a.flags == b.flags && a.setpoint_seq == b.setpoint_seq &&
         a.move_done == b.move_done && a.x_um == b.x_um && a.y_um == b.y_um &&
         a.yaw_urad == b.yaw_urad &&
         std::memcmp(a.joint_position, b.joint_position, sizeof a.joint_position) == 0 &&
         std::memcmp(a.joint_effort, b.joint_effort, sizeof a.joint_effort) == 0 &&
         a.last_error == b.last_error && a.error_joint == b.error_joint &&
         a.error_count == b.error_count && a.watchdog_trips == b.watchdog_trips &&
         a.frames_dropped == b.frames_dropped;
}

// One of every message, its body encoded, framed, decoded byte by byte and read back.
TEST(Messages, EveryMessageRoundTripsThroughAFrame) {
  Hello hello;
  hello.version = 7;
  HelloAck hello_ack;
  hello_ack.watchdog_ms = 200;
  Move move;
  move.move_id = 9, move.first_turn_urad = -785398, move.distance_um = 454500;
  move.last_turn_urad = 785398, move.speed_mm_s = 200, move.turn_mrad_s = 500;
  Setpoint setpoint;
  for (int j = 0; j < kJoints; ++j)
    setpoint.joint_target[j] = static_cast<int16_t>(-31416 + 4000 * j);
  setpoint.forward_mm_s = -300, setpoint.yaw_mrad_s = 250;
  Ack ack;
  ack.seq = 200, ack.type = 0x04, ack.result = AckResult::kRejected;
  Telemetry t;
  t.time_ms = 123456789, t.flags = kArmed | kMoving, t.setpoint_seq = 77, t.move_done = 9;
  t.x_um = -1000000, t.y_um = 2000000, t.yaw_urad = -3141592;
  for (int j = 0; j < kJoints; ++j) {
    t.joint_position[j] = static_cast<int16_t>(100 * j - 800);
    t.joint_effort[j] = static_cast<int16_t>(-20000 + 2500 * j);
  }
  t.last_error = ErrorCode::kOverCurrent, t.error_joint = 5, t.error_count = 65535;
  t.watchdog_trips = 3, t.frames_dropped = 4000000000u;

  FrameDecoder dut(BodyLength);
  uint8_t body[kMaxBody];
  const auto check = [&](MessageType type, size_t n, auto decoded, const auto& expected) {
    const auto frames = Feed(&dut, Frame(static_cast<uint8_t>(type), 42, body, n));
    ASSERT_EQ(frames.size(), 1u) << static_cast<int>(type);
    EXPECT_EQ(frames[0].type, static_cast<uint8_t>(type));
    EXPECT_EQ(frames[0].seq, 42);
    ASSERT_EQ(static_cast<int>(frames[0].body.size()), BodyLength(static_cast<uint8_t>(type)));
    ASSERT_TRUE(Decode(frames[0].body.data(), frames[0].body.size(), &decoded));
    EXPECT_TRUE(Same(decoded, expected)) << static_cast<int>(type);
  };
  check(MessageType::kHello, Encode(hello, body), Hello{}, hello);
  check(MessageType::kHelloAck, Encode(hello_ack, body), HelloAck{}, hello_ack);
  check(MessageType::kMove, Encode(move, body), Move{}, move);
  check(MessageType::kSetpoint, Encode(setpoint, body), Setpoint{}, setpoint);
  check(MessageType::kAck, Encode(ack, body), Ack{}, ack);
  check(MessageType::kTelemetry, Encode(t, body), Telemetry{}, t);
  // ARM and STOP have empty bodies.
  EXPECT_EQ(Feed(&dut, Frame(static_cast<uint8_t>(MessageType::kArm), 1, body, 0)).size(), 1u);
  EXPECT_EQ(Feed(&dut, Frame(static_cast<uint8_t>(MessageType::kStop), 2, body, 0)).size(), 1u);
  EXPECT_EQ(dut.counters().frames, 8u);
  EXPECT_EQ(dut.counters().dropped(), 0u);
  // Every body fits a frame.
  for (int type = 0; type < 256; ++type)
    EXPECT_LE(BodyLength(static_cast<uint8_t>(type)), static_cast<int>(kMaxBody));
}

TEST(Messages, OutOfRangeEnumsAndWrongLengthsAreRefused) {
  uint8_t body[kMaxBody] = {};
  Ack ack;
  const size_t n = Encode(ack, body);
  body[2] = 9;  // no such result
  EXPECT_FALSE(Decode(body, n, &ack));
  EXPECT_FALSE(Decode(body, n - 1, &ack));
  Telemetry t;
  EXPECT_FALSE(Decode(body, 10, &t));
}

// Every message's body at its length, one byte short and one byte long: only the first is
// decoded (a body shorter than its type says is never read past its end).
TEST(Messages, EveryBodyOneByteShortOrLongIsRefused) {
  uint8_t body[kMaxBody + 1] = {};
  Hello hello;
  HelloAck hello_ack;
  Move move;
  Setpoint setpoint;
  Ack ack;
  Telemetry telemetry;
  const struct {
    MessageType type;
    std::function<bool(size_t)> decode;
  } cases[] = {
      {MessageType::kHello, [&](size_t n) { return Decode(body, n, &hello); }},
      {MessageType::kHelloAck, [&](size_t n) { return Decode(body, n, &hello_ack); }},
      {MessageType::kMove, [&](size_t n) { return Decode(body, n, &move); }},
      {MessageType::kSetpoint, [&](size_t n) { return Decode(body, n, &setpoint); }},
      {MessageType::kAck, [&](size_t n) { return Decode(body, n, &ack); }},
      {MessageType::kTelemetry, [&](size_t n) { return Decode(body, n, &telemetry); }},
  };
  for (const auto& c : cases) {
    const size_t n = static_cast<size_t>(BodyLength(static_cast<uint8_t>(c.type)));
    EXPECT_TRUE(c.decode(n)) << static_cast<int>(c.type);
    EXPECT_FALSE(c.decode(n - 1)) << static_cast<int>(c.type);
    EXPECT_FALSE(c.decode(n + 1)) << static_cast<int>(c.type);
  }
  // And the decoder: a frame whose body is one byte short of its type's is dropped.
  FrameDecoder dut(BodyLength);
  const std::vector<uint8_t> short_move =
      Frame(static_cast<uint8_t>(MessageType::kMove), 1, body, BodyLength(0x04) - 1);
  const std::vector<uint8_t> long_ack =
      Frame(static_cast<uint8_t>(MessageType::kAck), 2, body, BodyLength(0x82) + 1);
  std::vector<uint8_t> bytes = short_move;
  bytes.insert(bytes.end(), long_ack.begin(), long_ack.end());
  EXPECT_TRUE(Feed(&dut, bytes).empty());
  EXPECT_EQ(dut.counters().bad_length, 2u);
}

TEST(FrameDecoder, ResynchronisesAfterGarbageAndCountsWhatItDropped) {
  FrameDecoder dut(BodyLength);
  std::vector<uint8_t> bytes(kMaxEncoded + 50, 0x55);  // too long: dropped at the delimiter
  bytes.push_back(0);
  for (uint8_t b : {3, 1, 1, 0}) bytes.push_back(b);  // valid COBS, too short
  const std::vector<uint8_t> arm = Frame(static_cast<uint8_t>(MessageType::kArm), 5, nullptr, 0);
  std::vector<uint8_t> bad_crc = arm;
  bad_crc[2] ^= 0x10;
  bytes.insert(bytes.end(), bad_crc.begin(), bad_crc.end());
  uint8_t body[kMaxBody] = {};
  // A HELLO with a body one byte long: its CRC is right, its length is not.
  const std::vector<uint8_t> short_hello =
      Frame(static_cast<uint8_t>(MessageType::kHello), 6, body, 1);
  bytes.insert(bytes.end(), short_hello.begin(), short_hello.end());
  bytes.insert(bytes.end(), arm.begin(), arm.end());
  const auto frames = Feed(&dut, bytes);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 5);
  EXPECT_EQ(dut.counters().too_long, 1u);
  EXPECT_EQ(dut.counters().too_short, 1u);
  EXPECT_EQ(dut.counters().bad_crc + dut.counters().bad_cobs, 1u);
  EXPECT_EQ(dut.counters().bad_length, 1u);
}

// A million frames of noise and of mutated valid frames: the decoder never crashes, never
// accepts noise, and never accepts a mutated frame as anything but the original.
TEST(FrameDecoder, AcceptsNoCorruptFrameInAMillion) {
  std::mt19937 rng(2026);
  FrameDecoder dut(BodyLength);
  uint8_t body[kMaxBody];
  const MessageType types[] = {MessageType::kHello,    MessageType::kArm,       MessageType::kMove,
                               MessageType::kSetpoint, MessageType::kTelemetry, MessageType::kAck};
  int accepted_noise = 0, accepted_wrong = 0, intact = 0;
  link::Frame f;
  for (int trial = 0; trial < 1000000; ++trial) {
    std::vector<uint8_t> bytes;
    Decoded original{};
    if (trial % 2 == 0) {
      // Noise: random bytes, sometimes with delimiters, ending in one.
      bytes.resize(1 + rng() % 160);
      for (auto& b : bytes) b = rng() % 8 == 0 ? 0 : static_cast<uint8_t>(rng());
      bytes.push_back(0);
    } else {
      const MessageType type = types[rng() % 6];
      const int n = BodyLength(static_cast<uint8_t>(type));
      for (int i = 0; i < n; ++i) body[i] = static_cast<uint8_t>(rng());
      original = {static_cast<uint8_t>(type), static_cast<uint8_t>(rng()), {body, body + n}};
      bytes = Frame(original.type, original.seq, body, n);
      // 1 to 4 mutations: flip bits, replace, insert or delete a byte.
      const int mutations = 1 + rng() % 4;
      for (int m = 0; m < mutations && !bytes.empty(); ++m) {
        const size_t at = rng() % bytes.size();
        switch (rng() % 4) {
          case 0:
            bytes[at] ^= static_cast<uint8_t>(1 + rng() % 255);
            break;
          case 1:
            bytes[at] = static_cast<uint8_t>(rng());
            break;
          case 2:
            bytes.insert(bytes.begin() + at, static_cast<uint8_t>(rng()));
            break;
          default:
            bytes.erase(bytes.begin() + at);
            break;
        }
      }
      bytes.push_back(0);  // whatever happened, the block ends
    }
    for (uint8_t b : bytes) {
      if (!dut.Push(b, &f)) continue;
      const Decoded got{f.type, f.seq, {f.body, f.body + f.body_length}};
      if (trial % 2 == 0) {
        ++accepted_noise;
      } else if (got == original) {
        ++intact;  // a mutation that cancelled out (a byte replaced by itself, say)
      } else {
        ++accepted_wrong;
      }
    }
  }
  EXPECT_EQ(accepted_noise, 0);
  EXPECT_EQ(accepted_wrong, 0);
  EXPECT_LT(intact, 20000);  // the mutations do change nearly every frame
  EXPECT_GT(dut.counters().dropped(), 900000u);
}

}  // namespace
}  // namespace planegrip::link
