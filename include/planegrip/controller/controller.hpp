#pragma once

// The motor controller's side of the serial link (docs/protocol.md): it decodes the host's
// frames, drives the joints and the tracks through a Hardware interface, runs the watchdog,
// and sends acknowledgements and telemetry. Portable: fixed-width types, no heap after
// construction, no exceptions, no OS calls (built with -fno-exceptions -fno-rtti), so that
// the microcontroller's firmware and the emulator run the same code.

#include <cstddef>
#include <cstdint>

#include "planegrip/link/frame.hpp"
#include "planegrip/link/messages.hpp"

namespace planegrip::controller {

/// What the controller drives: the microcontroller's motor drivers and encoders, or the
/// simulator. Angles in 1e-4 rad, efforts in mN m, odometry in micrometres and microradians.
class Hardware {
 public:
  /// Position targets for every joint, held until the next call.
  virtual void SetJointTargets(const int16_t target[link::kJoints]) = 0;
  /// The tracks' velocity: forward (mm/s) and turn rate (mrad/s).
  virtual void SetBaseVelocity(int16_t forward_mm_s, int16_t yaw_mrad_s) = 0;
  /// Starts a base move (turn, drive, turn) that runs on its own until done or stopped.
  virtual void StartMove(const link::Move& move) = 0;
  virtual bool MoveActive() = 0;
  virtual void StopMove() = 0;
  virtual void ReadJoints(int16_t position[link::kJoints], int16_t effort[link::kJoints]) = 0;
  virtual void ReadOdometry(int32_t* x_um, int32_t* y_um, int32_t* yaw_urad) = 0;

 protected:
  ~Hardware() = default;
};

/// Settings of the controller, with defaults for planegrip's robot.
struct ControllerConfig {
  /// No valid frame for this long: stop the tracks, hold the joints, report, and stay
  /// stopped until the host sends ARM.
  uint32_t watchdog_ms = 200;
  int16_t joint_lower[link::kJoints];       ///< 1e-4 rad; default -pi
  int16_t joint_upper[link::kJoints];       ///< default +pi
  int16_t effort_limit_mnm[link::kJoints];  ///< default 20 N m, the URDF's effort limit
  /// A joint over its effort limit this long is held where it is (over-current).
  uint32_t over_current_ms = 100;

  // The base's limits (docs/protocol.md, "Limits"). A SETPOINT's velocity beyond them is
  // clamped and reported (`speed_limit`); a MOVE beyond them is refused (`out_of_range`).
  // planegrip's tracks: the host drives at most 0.3 m/s (the carry) and turns at 0.5 rad/s.
  uint16_t max_forward_mm_s = 500;  ///< either way
  uint16_t max_yaw_mrad_s = 1500;   ///< either way
  /// The tracks' velocity changes by at most this per second towards what a SETPOINT asks
  /// (a stop, by STOP or the watchdog, is at once).
  uint32_t max_forward_accel_mm_s2 = 1000;
  uint32_t max_yaw_accel_mrad_s2 = 3000;
  int32_t max_move_distance_um = 5000000;  ///< a MOVE's drive, either way (5 m)
  int32_t max_move_turn_urad = 3141593;    ///< each of a MOVE's turns, either way (pi)
  uint32_t max_move_ms = 60000;            ///< a MOVE's planned duration
};

/// The defaults above, for every joint.
ControllerConfig DefaultControllerConfig();

class Controller {
 public:
  Controller(Hardware* hardware, const ControllerConfig& config);

  /// Feeds bytes received from the host at time `now_ms`, acting on each valid frame.
  void Receive(const uint8_t* data, size_t n, uint32_t now_ms);
  /// The watchdog, over-current and move bookkeeping; call once per control cycle.
  void Tick(uint32_t now_ms);
  /// Queues one telemetry frame (once per control cycle, after Tick).
  void QueueTelemetry(uint32_t now_ms);
  /// Takes up to `capacity` queued bytes for the host; returns how many.
  size_t Transmit(uint8_t* out, size_t capacity);

  bool armed() const { return armed_; }
  bool watchdog_tripped() const { return tripped_; }
  bool stopped() const { return stopped_; }
  uint32_t watchdog_trips() const { return watchdog_trips_; }
  /// When the watchdog last tripped (ms), and the last valid frame before it.
  uint32_t trip_time_ms() const { return trip_time_ms_; }
  uint32_t last_valid_frame_ms() const { return last_frame_ms_; }
  const link::FrameCounters& counters() const { return decoder_.counters(); }

 private:
  void Handle(const link::Frame& frame, uint32_t now_ms);
  void Hold();
  void Error(link::ErrorCode code, uint8_t joint);
  void Queue(link::MessageType type, const uint8_t* body, size_t n);
  void Acknowledge(const link::Frame& frame, link::AckResult result);
  link::AckResult StartMove(const link::Move& move);
  void RampBase(uint32_t now_ms);

  Hardware* hardware_;
  ControllerConfig config_;
  link::FrameDecoder decoder_;
  bool hello_ = false, armed_ = false, tripped_ = false, stopped_ = false;
  bool heard_ = false;  // a valid frame arrived since start
  uint32_t last_frame_ms_ = 0, trip_time_ms_ = 0, watchdog_trips_ = 0;
  int16_t targets_[link::kJoints] = {};
  bool have_targets_ = false;  // a SETPOINT has set targets_ since power-up
  uint32_t over_since_ms_[link::kJoints] = {};
  bool over_[link::kJoints] = {};
  uint8_t setpoint_seq_ = 0, move_id_ = 0, move_done_ = 0;
  bool moving_ = false;
  // The base velocity a SETPOINT asks for (clamped), and what the tracks are given, ramped
  // towards it in Tick.
  int16_t wanted_forward_ = 0, wanted_yaw_ = 0, forward_ = 0, yaw_ = 0;
  bool ticked_ = false;
  uint32_t last_tick_ms_ = 0;
  // The last acknowledged command since HELLO: a retransmission (same seq and type) is
  // acknowledged again without acting on it twice. Commands have their own counter at the
  // host, so a new command never repeats the last one's seq.
  bool acked_any_ = false;
  uint8_t acked_seq_ = 0, acked_type_ = 0;
  link::AckResult acked_result_ = link::AckResult::kOk;
  link::ErrorCode last_error_ = link::ErrorCode::kNone;
  uint8_t error_joint_ = 0xFF;
  uint16_t error_count_ = 0;
  uint8_t seq_ = 0;
  // The transmit queue: a ring of bytes.
  static constexpr size_t kQueue = 1024;
  uint8_t queue_[kQueue];
  size_t head_ = 0, size_ = 0;
  uint32_t queue_overflows_ = 0;
};

}  // namespace planegrip::controller
