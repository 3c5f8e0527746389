#include "planegrip/hw/link_robot.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "planegrip/core/error.hpp"

namespace planegrip::hw {
namespace {

using Clock = std::chrono::steady_clock;

int16_t ToUnits(double value, double unit) {
  return static_cast<int16_t>(std::clamp(std::lround(value / unit), -32767L, 32767L));
}

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// Reads all `n` bytes by `deadline`; false on a timeout, an error or the other end closing.
bool ReadAll(int fd, uint8_t* out, size_t n, Clock::time_point deadline) {
  size_t done = 0;
  while (done < n) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || poll(&p, 1, static_cast<int>(left)) <= 0) return false;
    const ssize_t r = read(fd, out + done, n - done);
    if (r <= 0) return false;
    done += static_cast<size_t>(r);
  }
  return true;
}

}  // namespace

DepthCamera SocketCamera(const std::string& path, int timeout_ms) {
  const int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (fd < 0 || path.size() >= sizeof address.sun_path) {
    if (fd >= 0) close(fd);
    throw InputError(path + ": cannot use this as the camera's socket");
  }
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    close(fd);
    throw InputError(path + ": cannot connect to the camera (" + strerror(errno) + ")");
  }
  // Shared by every copy of the function; closed with the last.
  const auto socket_fd = std::shared_ptr<int>(new int(fd), [](int* p) {
    close(*p);
    delete p;
  });
  const auto broken = std::make_shared<bool>(false);
  return [socket_fd, broken, timeout_ms]() {
    sensor::DepthImage image;
    if (*broken) return image;
    *broken = true;  // until this frame has arrived whole
    const uint8_t request = 'F';
    uint8_t header[8];
    const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
    if (send(*socket_fd, &request, 1, MSG_NOSIGNAL) != 1 ||
        !ReadAll(*socket_fd, header, sizeof header, deadline)) {
      return image;
    }
    const int width = header[0] | (header[1] << 8), height = header[2] | (header[3] << 8);
    if (width <= 0 || height <= 0 || width > 4096 || height > 4096) return image;
    std::vector<uint8_t> bytes(2 * static_cast<size_t>(width) * height);
    if (!ReadAll(*socket_fd, bytes.data(), bytes.size(), deadline)) return image;
    *broken = false;
    image.width = width;
    image.height = height;
    image.data.resize(static_cast<size_t>(width) * height);
    for (size_t i = 0; i < image.data.size(); ++i) {
      image.data[i] = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
    }
    return image;
  };
}

LinkRobot::LinkRobot(std::unique_ptr<BytePort> port, DepthCamera camera,
                     const kinematics::RobotModel& model, const LinkConfig& config)
    : port_(std::move(port)), camera_(std::move(camera)), model_(model), config_(config) {
  if (model.left_hand < 0 || model.right_hand < 0) throw InputError("link: the robot has no hands");
  // The hind legs stay stowed; the hands are where the protocol's leg order puts them.
  const kinematics::ArmPosture stowed = kinematics::StowedPosture();
  for (int k = 0; k < link::kJoints; ++k) {
    setpoint_.joint_target[k] = ToUnits(stowed.left[k % 4], 1e-4);
  }
  const std::array<int, 4> legs = kinematics::LegsInProtocolOrder(model);
  for (int k = 0; k < 4; ++k) {
    if (legs[k] == model.left_hand) hand_first_joint_[0] = 4 * k;
    if (legs[k] == model.right_hand) hand_first_joint_[1] = 4 * k;
    if (legs[k] < 0) continue;
    for (int j = 0; j < 4; ++j) joint_limits_[4 * k + j] = model.legs[legs[k]].limits[j];
  }
  last_telemetry_ = Clock::now();
  io_ = std::thread([this] { Run(); });
}

LinkRobot::~LinkRobot() {
  quit_ = true;
  if (io_.joinable()) io_.join();
}

void LinkRobot::SendFrame(link::MessageType type, uint8_t seq, const uint8_t* body, size_t n) {
  uint8_t frame[link::kMaxEncoded];
  const size_t length =
      link::EncodeFrame(static_cast<uint8_t>(type), seq, body, n, frame, sizeof frame);
  std::lock_guard<std::mutex> lock(write_mutex_);
  port_->Write(frame, length);
}

void LinkRobot::Lose(const std::string& why) {
  if (!lost_) message_ = why;
  lost_ = true;
  telemetry_arrived_.notify_all();
}

// The I/O thread: a SETPOINT every period, and everything that arrives.
void LinkRobot::Run() {
  auto next = Clock::now();
  const auto period =
      std::chrono::microseconds(static_cast<int64_t>(std::llround(config_.control_period_s * 1e6)));
  uint8_t buffer[512];
  link::Frame frame;
  while (!quit_) {
    const auto now = Clock::now();
    if (now >= next) {
      next += period;
      if (next < now) next = now + period;  // fell behind: do not burst
      std::unique_lock<std::mutex> lock(mutex_);
      // The heartbeat: a setpoint every period unless one went within the last period less
      // a fifth (the mission sends its own as each cycle begins, in step with the telemetry).
      // Not "within the last period": the last tick's own setpoint, sent a little after it,
      // then skipped this one, and the rate fell to about 55 Hz while the robot moved or
      // looked. The fifth is the jitter a tick may have.
      if (connected_ && !lost_ && now - last_setpoint_ >= period - period / 5) {
        lock.unlock();
        SendSetpoint();
        lock.lock();
      }
      if (have_telemetry_ && !lost_ &&
          now - last_telemetry_ > std::chrono::milliseconds(config_.loss_timeout_ms)) {
        Lose("link lost: no telemetry for " + std::to_string(config_.loss_timeout_ms) + " ms");
      }
    }
    const int wait_ms = static_cast<int>(std::max<int64_t>(
        0, std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count()));
    const long got = port_->Read(buffer, sizeof buffer, std::min(wait_ms, 5));
    if (got < 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      Lose("link lost: the serial device closed");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    for (long i = 0; i < got; ++i) {
      if (!decoder_.Push(buffer[i], &frame)) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      const auto type = static_cast<link::MessageType>(frame.type);
      if (type == link::MessageType::kTelemetry) {
        link::Telemetry t;
        if (!link::Decode(frame.body, frame.body_length, &t) || lost_ || !hello_acked_) continue;
        // Once the host has sent STOP nothing more is commanded (and the emulator's base
        // reports a stopped move's end at once).
        const std::string implausible = stopped_ ? std::string() : Implausible(t);
        if (!implausible.empty()) {
          // Nothing it says can be believed: stop the robot (one STOP, unacknowledged; the
          // watchdog stops it too once the host falls silent) and give the link up.
          SendFrame(link::MessageType::kStop, ++command_seq_, nullptr, 0);
          Lose("link fault: implausible telemetry (" + implausible + ")");
          continue;
        }
        telemetry_ = t;
        ++telemetry_count_;
        ++counters_.telemetry_received;
        have_telemetry_ = true;
        last_telemetry_ = Clock::now();
        telemetry_arrived_.notify_all();
      } else if (type == link::MessageType::kAck) {
        link::Ack ack;
        if (link::Decode(frame.body, frame.body_length, &ack) && pending_ &&
            ack.seq == pending_seq_ && ack.type == pending_type_) {
          answered_ = true;
          answer_ = ack.result;
          telemetry_arrived_.notify_all();
        }
      } else if (type == link::MessageType::kHelloAck) {
        link::HelloAck h;
        if (link::Decode(frame.body, frame.body_length, &h) && pending_ &&
            pending_type_ == static_cast<uint8_t>(link::MessageType::kHello) &&
            (h.version != link::kProtocolVersion || h.hello_seq == pending_seq_)) {
          hello_ack_ = h;
          hello_acked_ = true;
          have_telemetry_ = false;  // the next telemetry starts the checks afresh
          answered_ = true;
          answer_ = h.version == link::kProtocolVersion ? link::AckResult::kOk
                                                        : link::AckResult::kBadVersion;
          telemetry_arrived_.notify_all();
        }
      }
    }
    std::lock_guard<std::mutex> lock(mutex_);
    counters_.frames_dropped = decoder_.counters().dropped();
  }
}

void LinkRobot::SendSetpoint() {
  uint8_t body[link::kMaxBody];
  size_t n = 0;
  uint8_t seq = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n = link::Encode(setpoint_, body);
    seq = seq_++;
    ++counters_.setpoints_sent;
    last_setpoint_ = Clock::now();
  }
  SendFrame(link::MessageType::kSetpoint, seq, body, n);
}

bool LinkRobot::Command(link::MessageType type, const uint8_t* body, size_t n,
                        link::AckResult* result) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (lost_) return false;
  pending_ = true;
  answered_ = false;
  pending_type_ = static_cast<uint8_t>(type);
  pending_seq_ = ++command_seq_;
  const uint8_t seq = pending_seq_;
  for (int attempt = 0; attempt <= config_.retries; ++attempt) {
    if (attempt > 0) ++counters_.commands_retried;
    lock.unlock();
    SendFrame(type, seq, body, n);  // the same seq each time: acted on once
    lock.lock();
    if (telemetry_arrived_.wait_for(lock, std::chrono::milliseconds(config_.retry_ms),
                                    [&] { return answered_ || lost_; })) {
      break;
    }
  }
  pending_ = false;
  if (!answered_) {
    Lose("link lost: no answer to a command after " + std::to_string(config_.retries + 1) +
         " tries");
    return false;
  }
  *result = answer_;
  return !lost_;
}

bool LinkRobot::Connect() {
  uint8_t body[link::kMaxBody];
  link::AckResult result = link::AckResult::kOk;
  if (!Command(link::MessageType::kHello, body, link::Encode(link::Hello{}, body), &result)) {
    return false;
  }
  if (result != link::AckResult::kOk) {
    std::lock_guard<std::mutex> lock(mutex_);
    Lose("link: the controller speaks protocol version " + std::to_string(hello_ack_.version) +
         ", the host " + std::to_string(link::kProtocolVersion));
    return false;
  }
  if (!Command(link::MessageType::kArm, body, 0, &result)) return false;
  if (result != link::AckResult::kOk) {
    std::lock_guard<std::mutex> lock(mutex_);
    Lose("link: the controller refused ARM");
    return false;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  connected_ = true;
  last_telemetry_ = Clock::now();
  // The first telemetry after arming, so that odometry and the joints are known.
  const uint64_t seen = telemetry_count_;
  telemetry_arrived_.wait_for(lock, std::chrono::milliseconds(config_.loss_timeout_ms), [&] {
    return lost_ || (telemetry_count_ > seen && (telemetry_.flags & link::kArmed));
  });
  if (telemetry_count_ == seen) Lose("link lost: no telemetry after ARM");
  consumed_ = telemetry_count_;
  return !lost_;
}

sensor::DepthImage LinkRobot::Observe() { return camera_ ? camera_() : sensor::DepthImage{}; }

Pose2 LinkRobot::Odometry() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{telemetry_.x_um * 1e-6, telemetry_.y_um * 1e-6}, telemetry_.yaw_urad * 1e-6};
}

Pose2 LinkRobot::MoveTo(const Pose2& target) {
  // Turn towards the target, drive to it, turn to its heading: from where odometry is
  // (robot::PlanBaseMove: a target behind is reached backing up; the operator's "back 5 cm"
  // took 13 s of turning before).
  const Pose2 here = Odometry();
  const robot::BaseMove plan = robot::PlanBaseMove(here, target);
  link::Move move;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    move.move_id = ++move_id_;
    if (move_id_ == 0) move.move_id = move_id_ = 1;
  }
  move.first_turn_urad = static_cast<int32_t>(std::lround(plan.first_turn_rad * 1e6));
  move.distance_um = static_cast<int32_t>(std::lround(plan.distance_m * 1e6));
  move.last_turn_urad = static_cast<int32_t>(std::lround(plan.last_turn_rad * 1e6));
  move.speed_mm_s = static_cast<uint16_t>(std::lround(config_.move_speed_m_s * 1e3));
  move.turn_mrad_s = static_cast<uint16_t>(std::lround(config_.turn_rate_rad_s * 1e3));
  uint8_t body[link::kMaxBody];
  link::AckResult result = link::AckResult::kOk;
  if (!Command(link::MessageType::kMove, body, link::Encode(move, body), &result)) return here;
  if (result != link::AckResult::kOk) {
    std::lock_guard<std::mutex> lock(mutex_);
    Lose(result == link::AckResult::kOutOfRange
             ? "link: the controller refused the move as beyond its limits"
             : "link: the controller refused the move");
    return here;
  }
  // Wait until the move is done, as long as the motion takes and a few seconds more.
  const double expected_s =
      robot::MoveDuration(plan, {config_.move_speed_m_s, config_.turn_rate_rad_s});
  std::unique_lock<std::mutex> lock(mutex_);
  const bool done = telemetry_arrived_.wait_for(
      lock, std::chrono::milliseconds(static_cast<int64_t>(1000 * expected_s) + 3000), [&] {
        return lost_ ||
               (telemetry_.move_done == move.move_id && !(telemetry_.flags & link::kMoving));
      });
  if (!done && !lost_) Lose("link: the move did not end in time");
  consumed_ = telemetry_count_;
  lock.unlock();
  return Odometry();
}

void LinkRobot::SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  setpoint_.forward_mm_s = ToUnits(forward_m_s, 1e-3);
  setpoint_.yaw_mrad_s = ToUnits(yaw_rate_rad_s, 1e-3);
}

bool LinkRobot::SetArmTargets(const kinematics::ArmPosture& targets) {
  kinematics::ArmPosture clamped = targets;
  const bool within = kinematics::ClampToLimits(model_, &clamped);
  std::lock_guard<std::mutex> lock(mutex_);
  for (int j = 0; j < 4; ++j) {
    setpoint_.joint_target[hand_first_joint_[0] + j] = ToUnits(clamped.left[j], 1e-4);
    setpoint_.joint_target[hand_first_joint_[1] + j] = ToUnits(clamped.right[j], 1e-4);
  }
  return within;
}

robot::ArmState LinkRobot::ReadArms() const {
  std::lock_guard<std::mutex> lock(mutex_);
  robot::ArmState state;
  for (int j = 0; j < 4; ++j) {
    state.position_rad.left[j] = telemetry_.joint_position[hand_first_joint_[0] + j] * 1e-4;
    state.position_rad.right[j] = telemetry_.joint_position[hand_first_joint_[1] + j] * 1e-4;
    state.effort_nm.left[j] = telemetry_.joint_effort[hand_first_joint_[0] + j] * 1e-3;
    state.effort_nm.right[j] = telemetry_.joint_effort[hand_first_joint_[1] + j] * 1e-3;
  }
  return state;
}

bool LinkRobot::Cycle() {
  if (connected_) SendSetpoint();  // this cycle's targets, now
  std::unique_lock<std::mutex> lock(mutex_);
  telemetry_arrived_.wait_for(lock, std::chrono::milliseconds(config_.loss_timeout_ms),
                              [&] { return lost_ || telemetry_count_ > consumed_; });
  if (telemetry_count_ == consumed_ && !lost_) Lose("link lost: no telemetry");
  consumed_ = telemetry_count_;
  return !lost_ && !stopped_ && !(telemetry_.flags & (link::kWatchdogTripped | link::kStopped));
}

// Safe from any thread, beside a command in flight: STOP has its own seq and does not wait
// for its ACK but for the controller's telemetry to say it is stopped, resending as a
// command is resent.
void LinkRobot::EmergencyStop() {
  std::unique_lock<std::mutex> lock(mutex_);
  stopped_ = true;
  setpoint_.forward_mm_s = setpoint_.yaw_mrad_s = 0;
  const uint8_t seq = ++command_seq_;
  for (int attempt = 0; attempt <= config_.retries && !lost_; ++attempt) {
    if (attempt > 0) ++counters_.commands_retried;
    const uint64_t seen = telemetry_count_;
    lock.unlock();
    SendFrame(link::MessageType::kStop, seq, nullptr, 0);
    lock.lock();
    if (telemetry_arrived_.wait_for(lock, std::chrono::milliseconds(config_.retry_ms), [&] {
          return lost_ || (telemetry_count_ > seen && (telemetry_.flags & link::kStopped));
        })) {
      return;
    }
  }
}

robot::RobotStop LinkRobot::StopReason() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (lost_) return robot::RobotStop::kLinkLost;
  if (stopped_ || (telemetry_.flags & link::kStopped)) return robot::RobotStop::kEmergencyStop;
  if (telemetry_.flags & link::kWatchdogTripped) return robot::RobotStop::kControllerStopped;
  return robot::RobotStop::kNone;
}

std::string LinkRobot::StopMessage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return message_;
}

std::string LinkRobot::Implausible(const link::Telemetry& t) const {
  for (int j = 0; j < link::kJoints; ++j) {
    const double q = 1e-4 * t.joint_position[j], e = 1e-3 * t.joint_effort[j];
    const kinematics::JointLimits& limits = joint_limits_[j];
    if (q < limits.lower_rad - config_.plausible_joint_margin_rad ||
        q > limits.upper_rad + config_.plausible_joint_margin_rad) {
      return "joint " + std::to_string(j) + " at " + std::to_string(q) + " rad, beyond its limits";
    }
    if (std::abs(e) > config_.plausible_effort_nm) {
      return "joint " + std::to_string(j) + " effort " + std::to_string(e) + " N m";
    }
  }
  if (!have_telemetry_) return "";
  const link::Telemetry& last = telemetry_;
  const uint32_t step_ms = t.time_ms - last.time_ms;  // unsigned: right across a wrap
  if (step_ms == 0 || step_ms > static_cast<uint32_t>(config_.plausible_clock_step_ms)) {
    return "the controller's clock went from " + std::to_string(last.time_ms) + " to " +
           std::to_string(t.time_ms) + " ms";
  }
  const double dt = 1e-3 * step_ms;
  const double dx = 1e-6 * (static_cast<double>(t.x_um) - last.x_um);
  const double dy = 1e-6 * (static_cast<double>(t.y_um) - last.y_um);
  const double moved = std::hypot(dx, dy);
  if (moved > config_.plausible_speed_m_s * dt + 0.002) {
    return "odometry moved " + std::to_string(moved) + " m in " + std::to_string(step_ms) + " ms";
  }
  const double turned =
      std::abs(WrapAngle(1e-6 * (static_cast<double>(t.yaw_urad) - last.yaw_urad)));
  if (turned > config_.plausible_yaw_rate_rad_s * dt + 0.005) {
    return "odometry turned " + std::to_string(turned) + " rad in " + std::to_string(step_ms) +
           " ms";
  }
  return "";
}

LinkHealth LinkRobot::Health() const {
  LinkHealth h;
  h.counters = counters();
  std::lock_guard<std::mutex> lock(mutex_);
  if (telemetry_count_ > 0) {
    h.telemetry_age_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - last_telemetry_).count();
  }
  h.armed = telemetry_.flags & link::kArmed;
  h.stopped = telemetry_.flags & link::kStopped;
  h.watchdog_tripped = telemetry_.flags & link::kWatchdogTripped;
  h.moving = telemetry_.flags & link::kMoving;
  h.lost = lost_;
  h.controller_errors = telemetry_.error_count;
  return h;
}

LinkCounters LinkRobot::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  LinkCounters c = counters_;
  c.controller_frames_dropped = telemetry_.frames_dropped;
  c.watchdog_trips = telemetry_.watchdog_trips;
  return c;
}

}  // namespace planegrip::hw
