#include "planegrip/sim/emulator.hpp"

#include <algorithm>
#include <cmath>

#include "planegrip/core/error.hpp"

namespace planegrip::sim {
namespace {

int16_t Units(double value, double unit) {
  return static_cast<int16_t>(std::clamp(std::lround(value / unit), -32767L, 32767L));
}

}  // namespace

void ValidateFaults(const LinkFaults& f) {
  // Named as both front ends spell them: the emulator's option and --link-faults' key.
  const auto fail = [](const char* option, const char* key, const char* range) {
    throw InputError(std::string("link faults: --") + option + " (" + key + "=) must be " + range);
  };
  if (!(f.corrupt_rate >= 0.0 && f.corrupt_rate <= 1.0))
    fail("corrupt-rate", "corrupt", "in [0, 1]");
  if (!(f.drop_rate >= 0.0 && f.drop_rate <= 1.0)) fail("drop-rate", "drop", "in [0, 1]");
  if (!(f.latency_ms >= 0.0 && f.latency_ms <= 10000.0))
    fail("latency-ms", "latency_ms", "in [0, 10000]");
  if (!std::isfinite(f.cut_after_s)) fail("cut-after-s", "cut_after_s", "a number");
  if (!std::isfinite(f.cut_in_carry_s)) fail("cut-in-carry-s", "cut_in_carry_s", "a number");
}

// The controller's Hardware on the simulated robot: the hands' joints are the simulated
// arms, the hind legs stay stowed, a MOVE is the tracked base's move (with its slip), taking
// as long as the motion would.
class SimHardware final : public controller::Hardware {
 public:
  SimHardware(SimRobot* robot, const kinematics::RobotModel& model) : robot_(robot), model_(model) {
    const std::array<int, 4> legs = kinematics::LegsInProtocolOrder(model);
    for (int k = 0; k < 4; ++k) {
      if (legs[k] == model.left_hand) first_[0] = 4 * k;
      if (legs[k] == model.right_hand) first_[1] = 4 * k;
    }
  }
  double now_s = 0.0;

  void SetJointTargets(const int16_t target[link::kJoints]) override {
    kinematics::ArmPosture q;
    bool stowed = true;
    const kinematics::ArmPosture rest = kinematics::StowedPosture();
    for (int j = 0; j < 4; ++j) {
      q.left[j] = target[first_[0] + j] * 1e-4;
      q.right[j] = target[first_[1] + j] * 1e-4;
      stowed = stowed && std::abs(q.left[j] - rest.left[j]) < 2e-4 &&
               std::abs(q.right[j] - rest.right[j]) < 2e-4;
    }
    // The arms' physics starts with the first target away from the stowed posture.
    if (!stowed || arms_active_) {
      arms_active_ = true;
      robot_->SetArmTargets(q);
    }
  }
  void SetBaseVelocity(int16_t forward_mm_s, int16_t yaw_mrad_s) override {
    robot_->SetBaseVelocity(forward_mm_s * 1e-3, yaw_mrad_s * 1e-3);
  }
  void StartMove(const link::Move& m) override {
    if (MoveActive()) robot_->CutLastMoveShort(OdometryDuringMove());  // a newer move: from here
    const Pose2 here = robot_->Odometry();
    move_start_ = here;
    move_ = m;
    move_start_s_ = now_s;
    const double heading = here.yaw_rad + m.first_turn_urad * 1e-6;
    const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
    const Pose2 target{here.position_m + m.distance_um * 1e-6 * forward,
                       heading + m.last_turn_urad * 1e-6};
    robot_->MoveTo(target);
    arms_active_ = false;  // a move ends the arms' physics
    // The controller refuses a speed of 0 and fields beyond its limits; in double, no field
    // value overflows here either.
    const double turn = std::max(1.0, static_cast<double>(m.turn_mrad_s)) * 1e-3;
    const double speed = std::max(1.0, static_cast<double>(m.speed_mm_s)) * 1e-3;
    move_end_s_ = now_s +
                  (std::abs(static_cast<double>(m.first_turn_urad)) +
                   std::abs(static_cast<double>(m.last_turn_urad))) *
                      1e-6 / turn +
                  std::abs(static_cast<double>(m.distance_um)) * 1e-6 / speed;
  }
  bool MoveActive() override { return now_s < move_end_s_; }
  void StopMove() override {
    // The simulated base moved to the move's end at its start (SimRobot::MoveTo is one step):
    // a stop mid-move puts it where the base had got to, and there it stays.
    if (MoveActive()) robot_->CutLastMoveShort(OdometryDuringMove());
    move_end_s_ = 0.0;
  }
  void ReadJoints(int16_t position[link::kJoints], int16_t effort[link::kJoints]) override {
    const kinematics::ArmPosture rest = kinematics::StowedPosture();
    for (int j = 0; j < link::kJoints; ++j) {
      position[j] = Units(rest.left[j % 4], 1e-4);
      effort[j] = 0;
    }
    const robot::ArmState arms = robot_->ReadArms();
    for (int j = 0; j < 4; ++j) {
      position[first_[0] + j] = Units(arms.position_rad.left[j], 1e-4);
      position[first_[1] + j] = Units(arms.position_rad.right[j], 1e-4);
      effort[first_[0] + j] = Units(arms.effort_nm.left[j], 1e-3);
      effort[first_[1] + j] = Units(arms.effort_nm.right[j], 1e-3);
    }
  }
  void ReadOdometry(int32_t* x_um, int32_t* y_um, int32_t* yaw_urad) override {
    // docs/protocol.md: positions saturate at the int32 range (+-2147 m), the yaw is wrapped
    // to [-pi, pi].
    const Pose2 p = now_s < move_end_s_ ? OdometryDuringMove() : robot_->Odometry();
    const auto um = [](double m) {
      return static_cast<int32_t>(std::clamp(m * 1e6, -2147483647.0, 2147483647.0));
    };
    *x_um = um(p.position_m.x());
    *y_um = um(p.position_m.y());
    *yaw_urad = static_cast<int32_t>(std::lround(WrapAngle(p.yaw_rad) * 1e6));
  }

 private:
  // Odometry as a base running the move reports it, cycle by cycle: the planned turn, drive
  // and turn at the move's speeds from where it began, plus the part of the move's odometry
  // error (the end SimRobot reports against the planned end) that time has reached.
  Pose2 OdometryDuringMove() const {
    const double turn = std::max(1.0, static_cast<double>(move_.turn_mrad_s)) * 1e-3;
    const double speed = std::max(1.0, static_cast<double>(move_.speed_mm_s)) * 1e-3;
    const double first = move_.first_turn_urad * 1e-6, last = move_.last_turn_urad * 1e-6;
    const double distance = move_.distance_um * 1e-6;
    const double t1 = std::abs(first) / turn, t2 = std::abs(distance) / speed;
    const double t3 = std::abs(last) / turn, total = t1 + t2 + t3;
    const double t = std::clamp(now_s - move_start_s_, 0.0, total);
    const auto part = [](double t, double length) {
      return length > 0.0 ? std::clamp(t / length, 0.0, 1.0) : 1.0;
    };
    const double heading = move_start_.yaw_rad + first * part(t, t1);
    const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
    const Pose2 planned{move_start_.position_m + distance * part(t - t1, t2) * forward,
                        heading + last * part(t - t1 - t2, t3)};
    const Pose2 planned_end{
        move_start_.position_m + distance * Eigen::Vector2d(std::cos(move_start_.yaw_rad + first),
                                                            std::sin(move_start_.yaw_rad + first)),
        move_start_.yaw_rad + first + last};
    const Pose2 end = robot_->Odometry();
    const double f = total > 0.0 ? t / total : 1.0;
    return {planned.position_m + f * (end.position_m - planned_end.position_m),
            planned.yaw_rad + f * WrapAngle(end.yaw_rad - planned_end.yaw_rad)};
  }

  SimRobot* robot_;
  kinematics::RobotModel model_;
  Pose2 move_start_;
  link::Move move_;
  double move_start_s_ = 0.0;
  std::array<int, 2> first_{0, 4};
  bool arms_active_ = false;
  double move_end_s_ = 0.0;
};

Emulator::Emulator(const Scene& scene, const kinematics::RobotModel& model,
                   const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
                   const SlipConfig& slip, const PhysicsConfig& physics, const LinkFaults& faults)
    : robot_(scene, model, camera, noise, slip, physics), faults_(faults), rng_(faults.seed) {
  ValidateFaults(faults);
  hardware_ = std::make_unique<SimHardware>(&robot_, model);
  controller::ControllerConfig config = controller::DefaultControllerConfig();
  const std::array<int, 4> legs = kinematics::LegsInProtocolOrder(model);
  for (int k = 0; k < 4; ++k) {
    if (legs[k] < 0) continue;
    const kinematics::LegModel& leg = model.legs[legs[k]];
    for (int j = 0; j < 4; ++j) {
      config.joint_lower[4 * k + j] = Units(leg.limits[j].lower_rad, 1e-4);
      config.joint_upper[4 * k + j] = Units(leg.limits[j].upper_rad, 1e-4);
    }
  }
  controller_ = std::make_unique<controller::Controller>(hardware_.get(), config);
}

Emulator::~Emulator() = default;

double Emulator::control_period_s() const { return robot_.ControlPeriod(); }

void Emulator::Pass(Wire* wire, const uint8_t* bytes, size_t n, double now_s,
                    std::vector<uint8_t>* out) {
  const bool cut = (faults_.cut_after_s >= 0.0 && now_s >= faults_.cut_after_s) ||
                   (faults_.cut_in_carry_s >= 0.0 && carry_start_s_ >= 0.0 &&
                    now_s >= carry_start_s_ + faults_.cut_in_carry_s);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < n && !cut; ++i) {
    wire->partial.push_back(bytes[i]);
    // A block longer than any frame is no frame: passed on as it is (the receiver discards
    // it up to its delimiter) rather than kept until a 0x00 that may never come.
    if (bytes[i] != 0x00 && wire->partial.size() > 2 * link::kMaxEncoded) {
      std::vector<uint8_t> block;
      block.swap(wire->partial);
      wire->delayed.emplace_back(now_s + 1e-3 * faults_.latency_ms, std::move(block));
      continue;
    }
    if (bytes[i] != 0x00) continue;
    std::vector<uint8_t> frame;
    frame.swap(wire->partial);
    if (u(rng_) < faults_.drop_rate) {
      ++truth_.frames_dropped_on_wire;
      continue;
    }
    if (frame.size() > 1 && u(rng_) < faults_.corrupt_rate) {
      const size_t at = rng_() % (frame.size() - 1);
      frame[at] = static_cast<uint8_t>(frame[at] ^ (1 + rng_() % 255));
      ++truth_.frames_corrupted_on_wire;
    }
    wire->delayed.emplace_back(now_s + 1e-3 * faults_.latency_ms, std::move(frame));
  }
  while (!wire->delayed.empty() && wire->delayed.front().first <= now_s + 1e-9) {
    if (!cut) {
      const auto& frame = wire->delayed.front().second;
      out->insert(out->end(), frame.begin(), frame.end());
    }
    wire->delayed.pop_front();
  }
}

void Emulator::Step(const uint8_t* in, size_t n, double now_s, std::vector<uint8_t>* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The controller's millisecond clock advances from one cycle to the next, as its timer's.
  uint32_t now_ms = static_cast<uint32_t>(std::lround(now_s * 1e3));
  if (stepped_ && now_ms <= last_ms_) now_ms = last_ms_ + 1;
  stepped_ = true;
  last_ms_ = now_ms;
  hardware_->now_s = now_s;
  std::vector<uint8_t> received;
  Pass(&to_controller_, in, n, now_s, &received);
  controller_->Receive(received.data(), received.size(), now_ms);
  controller_->Tick(now_ms);
  if (controller_->watchdog_trips() > trips_seen_) {
    trips_seen_ = controller_->watchdog_trips();
    truth_.watchdog_trips.push_back(
        {controller_->trip_time_ms() * 1e-3, controller_->last_valid_frame_ms() * 1e-3});
  }
  if (carry_start_s_ < 0.0 && robot_.physics().carry_started) carry_start_s_ = now_s;
  robot_.Cycle();
  controller_->QueueTelemetry(now_ms);
  uint8_t bytes[1024];
  std::vector<uint8_t> sent;
  for (size_t k; (k = controller_->Transmit(bytes, sizeof bytes)) > 0;) {
    sent.insert(sent.end(), bytes, bytes + k);
  }
  Pass(&to_host_, sent.data(), sent.size(), now_s, out);
}

namespace {

// The view under the robot's lock, the rendering outside it: a slow render (a debug build
// takes some 300 ms) must not hold up the controller's cycle, as a camera on its own USB link
// would not.
sensor::DepthImage RenderApart(SimRobot& robot, std::mutex& robot_mutex, std::mutex& camera_mutex) {
  SimRobot::View view;
  {
    std::lock_guard<std::mutex> lock(robot_mutex);
    view = robot.PrepareView();
  }
  std::lock_guard<std::mutex> camera(camera_mutex);
  return robot.RenderView(view);
}

}  // namespace

sensor::DepthImage Emulator::Frame() { return RenderApart(robot_, mutex_, camera_mutex_); }

EmulatorTruth Emulator::Truth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  EmulatorTruth t = truth_;
  t.observed_from = robot_.observed_from();
  t.truth_after_move = robot_.truth_after_move();
  t.final_truth = robot_.truth();
  t.physics = robot_.physics();
  t.emergency_stopped = controller_->stopped();
  t.controller_frames = controller_->counters();
  return t;
}

Plant::Plant(const Scene& scene, const kinematics::RobotModel& model,
             const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
             const SlipConfig& slip, const PhysicsConfig& physics)
    : robot_(scene, model, camera, noise, slip, physics),
      hardware_(std::make_unique<SimHardware>(&robot_, model)) {}

Plant::~Plant() = default;

double Plant::control_period_s() const { return robot_.ControlPeriod(); }

link::Sense Plant::Step(const link::Actuate& a, double now_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  hardware_->now_s = now_s;
  if (a.move_op == link::MoveOp::kStop) {
    hardware_->StopMove();
    last_started_ = -1;
  }
  if (a.move_op == link::MoveOp::kStart && a.move.move_id != last_started_) {
    hardware_->StartMove(a.move);
    last_started_ = a.move.move_id;
  }
  hardware_->SetJointTargets(a.joint_target);
  hardware_->SetBaseVelocity(a.forward_mm_s, a.yaw_mrad_s);
  robot_.Cycle();
  link::Sense s;
  s.actuate_id = a.id;
  hardware_->ReadJoints(s.joint_position, s.joint_effort);
  hardware_->ReadOdometry(&s.x_um, &s.y_um, &s.yaw_urad);
  s.move_active = hardware_->MoveActive() ? 1 : 0;
  return s;
}

sensor::DepthImage Plant::Frame() { return RenderApart(robot_, mutex_, camera_mutex_); }

EmulatorTruth Plant::Truth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  EmulatorTruth t;
  t.observed_from = robot_.observed_from();
  t.truth_after_move = robot_.truth_after_move();
  t.final_truth = robot_.truth();
  t.physics = robot_.physics();
  return t;
}

}  // namespace planegrip::sim
