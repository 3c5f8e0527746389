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

  Hardware* hardware_;
  ControllerConfig config_;
  link::FrameDecoder decoder_;
  bool hello_ = false, armed_ = false, tripped_ = false, stopped_ = false;
  bool heard_ = false;  // a valid frame arrived since start
  uint32_t last_frame_ms_ = 0, trip_time_ms_ = 0, watchdog_trips_ = 0;
  int16_t targets_[link::kJoints] = {};
  uint32_t over_since_ms_[link::kJoints] = {};
  bool over_[link::kJoints] = {};
  uint8_t setpoint_seq_ = 0, move_id_ = 0, move_done_ = 0;
  bool moving_ = false;
  // The last acknowledged frame: a retransmission (same seq and type) is acknowledged again
  // without acting on it twice.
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
