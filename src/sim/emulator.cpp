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
class Emulator::Hardware final : public controller::Hardware {
 public:
  Hardware(SimRobot* robot, const kinematics::RobotModel& model) : robot_(robot), model_(model) {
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
    const Pose2 here = robot_->Odometry();
    const double heading = here.yaw_rad + m.first_turn_urad * 1e-6;
    const Eigen::Vector2d forward(std::cos(heading), std::sin(heading));
    const Pose2 target{here.position_m + m.distance_um * 1e-6 * forward,
                       heading + m.last_turn_urad * 1e-6};
    robot_->MoveTo(target);
    arms_active_ = false;  // a move ends the arms' physics
    const double turn = std::max(1, static_cast<int>(m.turn_mrad_s)) * 1e-3;
    const double speed = std::max(1, static_cast<int>(m.speed_mm_s)) * 1e-3;
    move_end_s_ = now_s + (std::abs(m.first_turn_urad) + std::abs(m.last_turn_urad)) * 1e-6 / turn +
                  std::abs(m.distance_um) * 1e-6 / speed;
  }
  bool MoveActive() override { return now_s < move_end_s_; }
  void StopMove() override { move_end_s_ = 0.0; }
  void ReadJoints(int16_t position[link::kJoints], int16_t effort[link::kJoints]) override {
    const kinematics::ArmPosture rest = kinematics::StowedPosture();
    for (int j = 0; j < link::kJoints; ++j) {
      position[j] = Units(rest.left[j % 4], 1e-4);
      effort[j] = 0;
    }
    const mission::ArmState arms = robot_->ReadArms();
    for (int j = 0; j < 4; ++j) {
      position[first_[0] + j] = Units(arms.position_rad.left[j], 1e-4);
      position[first_[1] + j] = Units(arms.position_rad.right[j], 1e-4);
      effort[first_[0] + j] = Units(arms.effort_nm.left[j], 1e-3);
      effort[first_[1] + j] = Units(arms.effort_nm.right[j], 1e-3);
    }
  }
  void ReadOdometry(int32_t* x_um, int32_t* y_um, int32_t* yaw_urad) override {
    const Pose2 p = robot_->Odometry();
    *x_um = static_cast<int32_t>(std::lround(p.position_m.x() * 1e6));
    *y_um = static_cast<int32_t>(std::lround(p.position_m.y() * 1e6));
    *yaw_urad = static_cast<int32_t>(std::lround(p.yaw_rad * 1e6));
  }

 private:
  SimRobot* robot_;
  kinematics::RobotModel model_;
  std::array<int, 2> first_{0, 4};
  bool arms_active_ = false;
  double move_end_s_ = 0.0;
};

Emulator::Emulator(const Scene& scene, const kinematics::RobotModel& model,
                   const sensor::PinholeCamera& camera, const TofNoiseConfig& noise,
                   const SlipConfig& slip, const PhysicsConfig& physics, const LinkFaults& faults)
    : robot_(scene, model, camera, noise, slip, physics), faults_(faults), rng_(faults.seed) {
  ValidateFaults(faults);
  hardware_ = std::make_unique<Hardware>(&robot_, model);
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
  const uint32_t now_ms = static_cast<uint32_t>(std::lround(now_s * 1e3));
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

sensor::DepthImage Emulator::Frame() {
  // The view under the lock, the rendering outside it: a slow render (a debug build takes
  // some 300 ms) must not hold up the controller's cycle, as a camera on its own USB link
  // would not.
  SimRobot::View view;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    view = robot_.PrepareView();
  }
  std::lock_guard<std::mutex> camera(camera_mutex_);
  return robot_.RenderView(view);
}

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

}  // namespace planegrip::sim
