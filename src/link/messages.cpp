#include "planegrip/link/messages.hpp"

namespace planegrip::link {
namespace {

// Little-endian writing and reading of fixed-width fields.
class Writer {
 public:
  explicit Writer(uint8_t* out) : out_(out) {}
  void U8(uint8_t v) { out_[n_++] = v; }
  void U16(uint16_t v) { U8(v & 0xFF), U8(v >> 8); }
  void U32(uint32_t v) { U16(v & 0xFFFF), U16(v >> 16); }
  void I16(int16_t v) { U16(static_cast<uint16_t>(v)); }
  void I32(int32_t v) { U32(static_cast<uint32_t>(v)); }
  size_t size() const { return n_; }

 private:
  uint8_t* out_;
  size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(const uint8_t* in) : in_(in) {}
  uint8_t U8() { return in_[n_++]; }
  uint16_t U16() {
    const uint16_t lo = U8();
    return static_cast<uint16_t>(lo | (U8() << 8));
  }
  uint32_t U32() {
    const uint32_t lo = U16();
    return lo | (static_cast<uint32_t>(U16()) << 16);
  }
  int16_t I16() { return static_cast<int16_t>(U16()); }
  int32_t I32() { return static_cast<int32_t>(U32()); }

 private:
  const uint8_t* in_;
  size_t n_ = 0;
};

constexpr int kHelloLength = 2;
constexpr int kHelloAckLength = 8;
constexpr int kMoveLength = 17;
constexpr int kSetpointLength = 2 * kJoints + 4;
constexpr int kAckLength = 3;
constexpr int kTelemetryLength = 4 + 2 + 1 + 1 + 12 + 4 * kJoints + 1 + 1 + 2 + 4 + 4;
constexpr int kActuateLength = 2 + 2 * kJoints + 4 + 1 + kMoveLength;
constexpr int kSenseLength = 2 + 4 * kJoints + 12 + 1;

}  // namespace

int BodyLength(uint8_t type) {
  switch (static_cast<MessageType>(type)) {
    case MessageType::kHello:
      return kHelloLength;
    case MessageType::kArm:
    case MessageType::kStop:
      return 0;
    case MessageType::kMove:
      return kMoveLength;
    case MessageType::kSetpoint:
      return kSetpointLength;
    case MessageType::kHelloAck:
      return kHelloAckLength;
    case MessageType::kAck:
      return kAckLength;
    case MessageType::kTelemetry:
      return kTelemetryLength;
  }
  return -1;
}

size_t Encode(const Hello& m, uint8_t* out) {
  Writer w(out);
  w.U16(m.version);
  return w.size();
}

size_t Encode(const HelloAck& m, uint8_t* out) {
  Writer w(out);
  w.U16(m.version);
  w.U8(m.joints);
  w.U8(m.hello_seq);
  w.U32(m.watchdog_ms);
  return w.size();
}

size_t Encode(const Move& m, uint8_t* out) {
  Writer w(out);
  w.U8(m.move_id);
  w.I32(m.first_turn_urad);
  w.I32(m.distance_um);
  w.I32(m.last_turn_urad);
  w.U16(m.speed_mm_s);
  w.U16(m.turn_mrad_s);
  return w.size();
}

size_t Encode(const Setpoint& m, uint8_t* out) {
  Writer w(out);
  for (int16_t q : m.joint_target) w.I16(q);
  w.I16(m.forward_mm_s);
  w.I16(m.yaw_mrad_s);
  return w.size();
}

size_t Encode(const Ack& m, uint8_t* out) {
  Writer w(out);
  w.U8(m.seq);
  w.U8(m.type);
  w.U8(static_cast<uint8_t>(m.result));
  return w.size();
}

size_t Encode(const Telemetry& m, uint8_t* out) {
  Writer w(out);
  w.U32(m.time_ms);
  w.U16(m.flags);
  w.U8(m.setpoint_seq);
  w.U8(m.move_done);
  w.I32(m.x_um);
  w.I32(m.y_um);
  w.I32(m.yaw_urad);
  for (int16_t q : m.joint_position) w.I16(q);
  for (int16_t e : m.joint_effort) w.I16(e);
  w.U8(static_cast<uint8_t>(m.last_error));
  w.U8(m.error_joint);
  w.U16(m.error_count);
  w.U32(m.watchdog_trips);
  w.U32(m.frames_dropped);
  return w.size();
}

bool Decode(const uint8_t* body, size_t n, Hello* m) {
  if (n != kHelloLength) return false;
  Reader r(body);
  m->version = r.U16();
  return true;
}

bool Decode(const uint8_t* body, size_t n, HelloAck* m) {
  if (n != kHelloAckLength) return false;
  Reader r(body);
  m->version = r.U16();
  m->joints = r.U8();
  m->hello_seq = r.U8();
  m->watchdog_ms = r.U32();
  return true;
}

bool Decode(const uint8_t* body, size_t n, Move* m) {
  if (n != kMoveLength) return false;
  Reader r(body);
  m->move_id = r.U8();
  m->first_turn_urad = r.I32();
  m->distance_um = r.I32();
  m->last_turn_urad = r.I32();
  m->speed_mm_s = r.U16();
  m->turn_mrad_s = r.U16();
  return true;
}

bool Decode(const uint8_t* body, size_t n, Setpoint* m) {
  if (n != kSetpointLength) return false;
  Reader r(body);
  for (int16_t& q : m->joint_target) q = r.I16();
  m->forward_mm_s = r.I16();
  m->yaw_mrad_s = r.I16();
  return true;
}

bool Decode(const uint8_t* body, size_t n, Ack* m) {
  if (n != kAckLength) return false;
  Reader r(body);
  m->seq = r.U8();
  m->type = r.U8();
  const uint8_t result = r.U8();
  if (result > static_cast<uint8_t>(AckResult::kOutOfRange)) return false;
  m->result = static_cast<AckResult>(result);
  return true;
}

bool Decode(const uint8_t* body, size_t n, Telemetry* m) {
  if (n != kTelemetryLength) return false;
  Reader r(body);
  m->time_ms = r.U32();
  m->flags = r.U16();
  m->setpoint_seq = r.U8();
  m->move_done = r.U8();
  m->x_um = r.I32();
  m->y_um = r.I32();
  m->yaw_urad = r.I32();
  for (int16_t& q : m->joint_position) q = r.I16();
  for (int16_t& e : m->joint_effort) e = r.I16();
  const uint8_t error = r.U8();
  if (error > static_cast<uint8_t>(ErrorCode::kOutOfRange)) return false;
  m->last_error = static_cast<ErrorCode>(error);
  m->error_joint = r.U8();
  m->error_count = r.U16();
  m->watchdog_trips = r.U32();
  m->frames_dropped = r.U32();
  return true;
}

int PlantBodyLength(uint8_t type) {
  switch (static_cast<PlantType>(type)) {
    case PlantType::kActuate:
      return kActuateLength;
    case PlantType::kSense:
      return kSenseLength;
  }
  return -1;
}

size_t Encode(const Actuate& m, uint8_t* out) {
  Writer w(out);
  w.U16(m.id);
  for (int16_t t : m.joint_target) w.I16(t);
  w.I16(m.forward_mm_s);
  w.I16(m.yaw_mrad_s);
  w.U8(static_cast<uint8_t>(m.move_op));
  return w.size() + Encode(m.move, out + w.size());
}

size_t Encode(const Sense& m, uint8_t* out) {
  Writer w(out);
  w.U16(m.actuate_id);
  for (int16_t p : m.joint_position) w.I16(p);
  for (int16_t e : m.joint_effort) w.I16(e);
  w.I32(m.x_um);
  w.I32(m.y_um);
  w.I32(m.yaw_urad);
  w.U8(m.move_active);
  return w.size();
}

bool Decode(const uint8_t* body, size_t n, Actuate* m) {
  if (n != static_cast<size_t>(kActuateLength)) return false;
  Reader r(body);
  m->id = r.U16();
  for (int16_t& t : m->joint_target) t = r.I16();
  m->forward_mm_s = r.I16();
  m->yaw_mrad_s = r.I16();
  const uint8_t op = r.U8();
  if (op > static_cast<uint8_t>(MoveOp::kStop)) return false;
  m->move_op = static_cast<MoveOp>(op);
  return Decode(body + (kActuateLength - kMoveLength), kMoveLength, &m->move);
}

bool Decode(const uint8_t* body, size_t n, Sense* m) {
  if (n != static_cast<size_t>(kSenseLength)) return false;
  Reader r(body);
  m->actuate_id = r.U16();
  for (int16_t& p : m->joint_position) p = r.I16();
  for (int16_t& e : m->joint_effort) e = r.I16();
  m->x_um = r.I32();
  m->y_um = r.I32();
  m->yaw_urad = r.I32();
  m->move_active = r.U8();
  return m->move_active <= 1;
}

}  // namespace planegrip::link
