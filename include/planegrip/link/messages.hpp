#pragma once

// The messages of planegrip's serial link, each a fixed-width little-endian body
// (docs/protocol.md gives every byte). Portable like frame.hpp: no heap, no exceptions.

#include <cstddef>
#include <cstdint>

namespace planegrip::link {

/// The protocol's version; HELLO and HELLO_ACK carry it, and both ends must agree. Version 2:
/// acknowledged commands are numbered by their own counter (a new command's seq can no longer
/// equal the last one's), HELLO starts a connection afresh, HELLO_ACK echoes HELLO's seq, and
/// the controller refuses what is beyond its limits.
constexpr uint16_t kProtocolVersion = 2;
/// Joints the controller drives: four legs of four (hip yaw, shoulder, elbow, wrist), in the
/// order front-left, front-right, hind-left, hind-right.
constexpr int kJoints = 16;

enum class MessageType : uint8_t {
  // Host to controller.
  kHello = 0x01,     ///< acknowledged (by HELLO_ACK): the version handshake
  kArm = 0x02,       ///< acknowledged: enable drives, clear a watchdog trip or an e-stop
  kStop = 0x03,      ///< acknowledged: emergency stop, latched until ARM
  kMove = 0x04,      ///< acknowledged: a base move (turn, drive, turn) on odometry
  kSetpoint = 0x10,  ///< streamed, latest wins: joint targets and base velocity
  // Controller to host.
  kHelloAck = 0x81,
  kAck = 0x82,
  kTelemetry = 0x90,  ///< streamed, latest wins
};

/// The body length of each type, or -1 for an unknown one (FrameDecoder's table).
int BodyLength(uint8_t type);

struct Hello {
  uint16_t version = kProtocolVersion;
};

struct HelloAck {
  uint16_t version = kProtocolVersion;
  uint8_t joints = kJoints;
  uint8_t hello_seq = 0;     ///< the seq of the HELLO it answers
  uint32_t watchdog_ms = 0;  ///< the controller's watchdog timeout
};

/// Empty bodies: ARM and STOP carry only their type and sequence number.
struct Arm {};
struct Stop {};

/// A base move relative to where the base is: turn on the spot, drive straight, turn.
struct Move {
  uint8_t move_id = 0;          ///< echoed in telemetry when the move is done
  int32_t first_turn_urad = 0;  ///< microradians, counter-clockwise
  int32_t distance_um = 0;      ///< micrometres, forward
  int32_t last_turn_urad = 0;
  uint16_t speed_mm_s = 0;   ///< driving speed, mm/s
  uint16_t turn_mrad_s = 0;  ///< turning speed, mrad/s
};

/// Joint targets and the base's velocity, sent every control cycle; also the heartbeat that
/// keeps the watchdog from tripping.
struct Setpoint {
  int16_t joint_target[kJoints] = {};  ///< 1e-4 rad
  int16_t forward_mm_s = 0;
  int16_t yaw_mrad_s = 0;
};

enum class AckResult : uint8_t {
  kOk = 0,
  kRejected = 1,  ///< not allowed now (a move while not armed)
  kBadVersion = 2,
  kOutOfRange = 3,  ///< a field beyond the controller's limits (a MOVE too long, too fast)
};

struct Ack {
  uint8_t seq = 0;   ///< of the acknowledged frame
  uint8_t type = 0;  ///< its type
  AckResult result = AckResult::kOk;
};

/// Telemetry status flags.
enum StatusFlag : uint16_t {
  kArmed = 1u << 0,            ///< drives enabled (after ARM)
  kWatchdogTripped = 1u << 1,  ///< no valid frame for watchdog_ms: stopped, latched
  kStopped = 1u << 2,          ///< emergency stop by STOP: latched
  kMoving = 1u << 3,           ///< a MOVE is under way
};

/// The controller's error reports (telemetry's last_error), latched until the next.
enum class ErrorCode : uint8_t {
  kNone = 0,
  kJointLimit = 1,   ///< a target outside the joint's limits was clamped
  kOverCurrent = 2,  ///< a joint's effort over its limit: held where it is
  kWatchdog = 3,     ///< the watchdog tripped
  kNotArmed = 4,     ///< a setpoint or move while not armed was ignored
  kSpeedLimit = 5,   ///< a setpoint's base velocity beyond the limits was clamped
  kOutOfRange = 6,   ///< a MOVE beyond the limits was refused
};

struct Telemetry {
  uint32_t time_ms = 0;                      ///< the controller's clock
  uint16_t flags = 0;                        ///< StatusFlag bits
  uint8_t setpoint_seq = 0;                  ///< the sequence number of the last setpoint applied
  uint8_t move_done = 0;                     ///< the id of the last move completed
  int32_t x_um = 0, y_um = 0, yaw_urad = 0;  ///< odometry from where it started
  int16_t joint_position[kJoints] = {};      ///< 1e-4 rad
  int16_t joint_effort[kJoints] = {};        ///< mN m
  ErrorCode last_error = ErrorCode::kNone;
  uint8_t error_joint = 0xFF;  ///< the joint it concerns, 0xFF for none
  uint16_t error_count = 0;    ///< errors since start (wraps)
  uint32_t watchdog_trips = 0;
  uint32_t frames_dropped = 0;  ///< frames the controller's decoder dropped
};

/// Each message's body: Encode writes exactly BodyLength(type) bytes into `out` and returns
/// that length; Decode reads a body of that length and returns false when a field is out of
/// range (an unknown enum value).
size_t Encode(const Hello& m, uint8_t* out);
size_t Encode(const HelloAck& m, uint8_t* out);
size_t Encode(const Move& m, uint8_t* out);
size_t Encode(const Setpoint& m, uint8_t* out);
size_t Encode(const Ack& m, uint8_t* out);
size_t Encode(const Telemetry& m, uint8_t* out);
bool Decode(const uint8_t* body, size_t n, Hello* m);
bool Decode(const uint8_t* body, size_t n, HelloAck* m);
bool Decode(const uint8_t* body, size_t n, Move* m);
bool Decode(const uint8_t* body, size_t n, Setpoint* m);
bool Decode(const uint8_t* body, size_t n, Ack* m);
bool Decode(const uint8_t* body, size_t n, Telemetry* m);

// The plant link (docs/firmware.md): in hardware-in-the-loop emulation, the firmware's
// drivers are answered by the simulator over a second serial line, with the same framing.
// Each control cycle the firmware sends ACTUATE (what the drivers would be told) and the
// simulator answers SENSE (what the encoders and current sensors would read). Not part of
// the host's protocol: BodyLength() knows neither type, PlantBodyLength() both.
enum class PlantType : uint8_t {
  kActuate = 0x20,  ///< firmware to plant
  kSense = 0xA0,    ///< plant to firmware
};
enum class MoveOp : uint8_t { kNone = 0, kStart = 1, kStop = 2 };

struct Actuate {
  uint16_t id = 0;  ///< +1 each cycle; SENSE echoes the last it applied (16 bits: a backlog
                    ///< of stale ACTUATEs never wraps it)
  int16_t joint_target[kJoints] = {};  ///< 1e-4 rad
  int16_t forward_mm_s = 0, yaw_mrad_s = 0;
  MoveOp move_op = MoveOp::kNone;  ///< a move started or stopped in this cycle
  Move move;                       ///< the move started (kStart)
};

struct Sense {
  uint16_t actuate_id = 0;  ///< the last ACTUATE applied
  int16_t joint_position[kJoints] = {};
  int16_t joint_effort[kJoints] = {};
  int32_t x_um = 0, y_um = 0, yaw_urad = 0;
  uint8_t move_active = 0;
};

int PlantBodyLength(uint8_t type);
size_t Encode(const Actuate& m, uint8_t* out);
size_t Encode(const Sense& m, uint8_t* out);
bool Decode(const uint8_t* body, size_t n, Actuate* m);
bool Decode(const uint8_t* body, size_t n, Sense* m);

}  // namespace planegrip::link
