#include "planegrip/controller/controller.hpp"

namespace planegrip::controller {

ControllerConfig DefaultControllerConfig() {
  ControllerConfig config;
  for (int j = 0; j < link::kJoints; ++j) {
    config.joint_lower[j] = -31416;
    config.joint_upper[j] = 31416;
    config.effort_limit_mnm[j] = 20000;
  }
  return config;
}

Controller::Controller(Hardware* hardware, const ControllerConfig& config)
    : hardware_(hardware), config_(config), decoder_(link::BodyLength) {
  int16_t effort[link::kJoints];
  hardware_->ReadJoints(targets_, effort);  // hold where the joints are
}

void Controller::Receive(const uint8_t* data, size_t n, uint32_t now_ms) {
  link::Frame frame;
  for (size_t i = 0; i < n; ++i) {
    if (decoder_.Push(data[i], &frame)) Handle(frame, now_ms);
  }
}

void Controller::Error(link::ErrorCode code, uint8_t joint) {
  last_error_ = code;
  error_joint_ = joint;
  ++error_count_;
}

// Tracks stopped; the joints held at the last targets a SETPOINT gave them, or where they
// are when none has since power-up. Not at their measured angles: a hand's squeeze is its
// target's depth past the contact, so holding where the fingers are lets a gripped object
// fall (found in the loop: the host's mission ended, the watchdog tripped, the carried box
// slipped 28 mm). The host streams targets in steps of one cycle, so holding the last stops a
// motion within one step. A joint held for over-current stays at its measured angle.
void Controller::Hold() {
  hardware_->StopMove();
  hardware_->SetBaseVelocity(0, 0);
  wanted_forward_ = wanted_yaw_ = forward_ = yaw_ = 0;
  if (!have_targets_) {
    int16_t effort[link::kJoints];
    hardware_->ReadJoints(targets_, effort);
  }
  hardware_->SetJointTargets(targets_);
  if (moving_) move_done_ = move_id_;  // a move ended by STOP, the watchdog or HELLO has ended
  moving_ = false;
}

void Controller::Queue(link::MessageType type, const uint8_t* body, size_t n) {
  uint8_t frame[link::kMaxEncoded];
  const size_t length =
      link::EncodeFrame(static_cast<uint8_t>(type), seq_++, body, n, frame, sizeof frame);
  if (length == 0 || size_ + length > kQueue) {
    ++queue_overflows_;  // the host is not reading: drop, never block
    return;
  }
  for (size_t i = 0; i < length; ++i) queue_[(head_ + size_ + i) % kQueue] = frame[i];
  size_ += length;
}

void Controller::Acknowledge(const link::Frame& frame, link::AckResult result) {
  acked_any_ = true;
  acked_seq_ = frame.seq;
  acked_type_ = frame.type;
  acked_result_ = result;
  link::Ack ack;
  ack.seq = frame.seq;
  ack.type = frame.type;
  ack.result = result;
  uint8_t body[link::kMaxBody];
  Queue(link::MessageType::kAck, body, link::Encode(ack, body));
}

void Controller::Handle(const link::Frame& frame, uint32_t now_ms) {
  heard_ = true;
  last_frame_ms_ = now_ms;
  const auto type = static_cast<link::MessageType>(frame.type);
  if (type == link::MessageType::kSetpoint) {
    link::Setpoint setpoint;
    if (!link::Decode(frame.body, frame.body_length, &setpoint)) return;
    if (!armed_) {
      if (last_error_ != link::ErrorCode::kNotArmed) Error(link::ErrorCode::kNotArmed, 0xFF);
      return;
    }
    for (int j = 0; j < link::kJoints; ++j) {
      int16_t q = setpoint.joint_target[j];
      if (q < config_.joint_lower[j] || q > config_.joint_upper[j]) {
        q = q < config_.joint_lower[j] ? config_.joint_lower[j] : config_.joint_upper[j];
        Error(link::ErrorCode::kJointLimit, static_cast<uint8_t>(j));
      }
      // A joint held for over-current keeps its hold until the host re-arms.
      if (!over_[j]) targets_[j] = q;
    }
    have_targets_ = true;
    hardware_->SetJointTargets(targets_);
    // The base's velocity within its limits; the tracks reach it at the limits' acceleration
    // (RampBase, each Tick).
    const int32_t max_v = config_.max_forward_mm_s, max_w = config_.max_yaw_mrad_s;
    const int32_t v = setpoint.forward_mm_s, w = setpoint.yaw_mrad_s;
    if (v < -max_v || v > max_v || w < -max_w || w > max_w) {
      Error(link::ErrorCode::kSpeedLimit, 0xFF);
    }
    wanted_forward_ = static_cast<int16_t>(v < -max_v ? -max_v : v > max_v ? max_v : v);
    wanted_yaw_ = static_cast<int16_t>(w < -max_w ? -max_w : w > max_w ? max_w : w);
    setpoint_seq_ = frame.seq;
    return;
  }
  if (type == link::MessageType::kHello) {
    link::Hello hello;
    if (!link::Decode(frame.body, frame.body_length, &hello)) return;
    hello_ = hello.version == link::kProtocolVersion;
    // A new connection: nothing of the last one's commands is remembered (its first command
    // may well reuse their seq), and nothing moves until it arms.
    Hold();
    armed_ = false;
    acked_any_ = false;
    link::HelloAck reply;
    reply.watchdog_ms = config_.watchdog_ms;
    reply.hello_seq = frame.seq;
    uint8_t body[link::kMaxBody];
    Queue(link::MessageType::kHelloAck, body, link::Encode(reply, body));
    return;
  }
  if (type != link::MessageType::kArm && type != link::MessageType::kStop &&
      type != link::MessageType::kMove) {
    return;  // the controller's own messages, sent back: ignored
  }
  // Acknowledged commands: a retransmission is acknowledged again, not acted on twice.
  if (acked_any_ && frame.seq == acked_seq_ && frame.type == acked_type_) {
    Acknowledge(frame, acked_result_);
    return;
  }
  if (type == link::MessageType::kStop) {
    Hold();
    stopped_ = true;
    armed_ = false;
    Acknowledge(frame, link::AckResult::kOk);
  } else if (type == link::MessageType::kArm) {
    if (!hello_) {
      Acknowledge(frame, link::AckResult::kBadVersion);
      return;
    }
    Hold();
    armed_ = true;
    tripped_ = stopped_ = false;
    for (int j = 0; j < link::kJoints; ++j) over_[j] = false;
    Acknowledge(frame, link::AckResult::kOk);
  } else {
    link::Move move;
    if (!link::Decode(frame.body, frame.body_length, &move)) return;  // cannot happen: length
    Acknowledge(frame, StartMove(move));
  }
}

link::AckResult Controller::StartMove(const link::Move& move) {
  if (!armed_) {
    Error(link::ErrorCode::kNotArmed, 0xFF);
    return link::AckResult::kRejected;
  }
  // Every field within the limits, in 64-bit arithmetic (no field value overflows it).
  const auto within = [](int32_t value, int32_t limit) {
    return static_cast<int64_t>(value) >= -static_cast<int64_t>(limit) && value <= limit;
  };
  const int64_t first = move.first_turn_urad, last = move.last_turn_urad;
  const int64_t distance = move.distance_um;
  bool ok = within(move.first_turn_urad, config_.max_move_turn_urad) &&
            within(move.last_turn_urad, config_.max_move_turn_urad) &&
            within(move.distance_um, config_.max_move_distance_um) && move.speed_mm_s > 0 &&
            move.speed_mm_s <= config_.max_forward_mm_s && move.turn_mrad_s > 0 &&
            move.turn_mrad_s <= config_.max_yaw_mrad_s;
  if (ok) {
    // The planned duration (ms): turns at turn_mrad_s, the drive at speed_mm_s.
    const int64_t turns_ms = ((first < 0 ? -first : first) + (last < 0 ? -last : last)) /
                             static_cast<int64_t>(move.turn_mrad_s);
    const int64_t drive_ms = (distance < 0 ? -distance : distance) / move.speed_mm_s;
    ok = turns_ms + drive_ms <= static_cast<int64_t>(config_.max_move_ms);
  }
  if (!ok) {
    Error(link::ErrorCode::kOutOfRange, 0xFF);
    return link::AckResult::kOutOfRange;
  }
  hardware_->SetBaseVelocity(0, 0);
  wanted_forward_ = wanted_yaw_ = forward_ = yaw_ = 0;
  hardware_->StartMove(move);
  moving_ = true;
  move_id_ = move.move_id;
  return link::AckResult::kOk;
}

// The tracks' velocity towards what the last SETPOINT asked, by at most the acceleration
// limits times the time since the last Tick (at most 100 ms of it).
void Controller::RampBase(uint32_t now_ms) {
  uint32_t dt_ms = ticked_ ? now_ms - last_tick_ms_ : 0;  // unsigned: right across a wrap
  if (dt_ms > 100) dt_ms = 100;
  ticked_ = true;
  last_tick_ms_ = now_ms;
  if (!armed_ || moving_) return;
  const auto step = [dt_ms](int16_t now, int16_t wanted, uint32_t accel) {
    const int32_t most = static_cast<int32_t>(accel * dt_ms / 1000);
    const int32_t change = static_cast<int32_t>(wanted) - now;
    if (change > most) return static_cast<int16_t>(now + most);
    if (change < -most) return static_cast<int16_t>(now - most);
    return wanted;
  };
  const int16_t forward = step(forward_, wanted_forward_, config_.max_forward_accel_mm_s2);
  const int16_t yaw = step(yaw_, wanted_yaw_, config_.max_yaw_accel_mrad_s2);
  if (forward != forward_ || yaw != yaw_) hardware_->SetBaseVelocity(forward, yaw);
  forward_ = forward, yaw_ = yaw;
}

void Controller::Tick(uint32_t now_ms) {
  // The watchdog: armed, and no valid frame for watchdog_ms.
  if (armed_ && heard_ && now_ms - last_frame_ms_ > config_.watchdog_ms) {
    Hold();
    armed_ = false;
    tripped_ = true;
    trip_time_ms_ = now_ms;
    ++watchdog_trips_;
    Error(link::ErrorCode::kWatchdog, 0xFF);
  }
  if (moving_ && !hardware_->MoveActive()) {
    moving_ = false;
    move_done_ = move_id_;
  }
  RampBase(now_ms);
  // Over-current: a joint over its effort limit for over_current_ms is held where it is.
  int16_t position[link::kJoints], effort[link::kJoints];
  hardware_->ReadJoints(position, effort);
  bool hold = false;
  for (int j = 0; j < link::kJoints; ++j) {
    const int32_t e = effort[j] < 0 ? -static_cast<int32_t>(effort[j]) : effort[j];
    if (e <= config_.effort_limit_mnm[j]) {
      over_since_ms_[j] = now_ms;
      continue;
    }
    if (!over_[j] && now_ms - over_since_ms_[j] > config_.over_current_ms) {
      over_[j] = true;
      targets_[j] = position[j];
      hold = true;
      Error(link::ErrorCode::kOverCurrent, static_cast<uint8_t>(j));
    }
  }
  if (hold) hardware_->SetJointTargets(targets_);
}

void Controller::QueueTelemetry(uint32_t now_ms) {
  link::Telemetry t;
  t.time_ms = now_ms;
  t.flags =
      static_cast<uint16_t>((armed_ ? link::kArmed : 0) | (tripped_ ? link::kWatchdogTripped : 0) |
                            (stopped_ ? link::kStopped : 0) | (moving_ ? link::kMoving : 0));
  t.setpoint_seq = setpoint_seq_;
  t.move_done = move_done_;
  hardware_->ReadOdometry(&t.x_um, &t.y_um, &t.yaw_urad);
  hardware_->ReadJoints(t.joint_position, t.joint_effort);
  t.last_error = last_error_;
  t.error_joint = error_joint_;
  t.error_count = error_count_;
  t.watchdog_trips = watchdog_trips_;
  t.frames_dropped = decoder_.counters().dropped();
  uint8_t body[link::kMaxBody];
  Queue(link::MessageType::kTelemetry, body, link::Encode(t, body));
}

size_t Controller::Transmit(uint8_t* out, size_t capacity) {
  size_t n = 0;
  while (n < capacity && size_ > 0) {
    out[n++] = queue_[head_];
    head_ = (head_ + 1) % kQueue;
    --size_;
  }
  return n;
}

}  // namespace planegrip::controller
