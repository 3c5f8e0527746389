#include "planegrip/mission/grip_controller.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "planegrip/core/error.hpp"

namespace planegrip::mission {
namespace {

constexpr double kGravity = 9.81;

double Smooth(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Minimum-jerk progress along a path, 0 to 1.
double MinimumJerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

std::string Mm(double m) {
  return std::to_string(static_cast<int>(std::lround(m * 1000.0))) + " mm";
}
std::string Newtons(double n) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f N", n);
  return text;
}
const char* HandName(int side) { return side == 0 ? "left" : "right"; }

kinematics::ArmPosture Lerp(const kinematics::ArmPosture& a, const kinematics::ArmPosture& b,
                            double s) {
  kinematics::ArmPosture p;
  for (int j = 0; j < 4; ++j) {
    p.left[j] = a.left[j] + s * (b.left[j] - a.left[j]);
    p.right[j] = a.right[j] + s * (b.right[j] - a.right[j]);
  }
  return p;
}

std::array<double, 4>& Side(kinematics::ArmPosture& p, int side) {
  return side == 0 ? p.left : p.right;
}
const std::array<double, 4>& Side(const kinematics::ArmPosture& p, int side) {
  return side == 0 ? p.left : p.right;
}

// One run of the controller: the motion, the commanded posture, and what the joints sensed.
class Runner {
 public:
  Runner(Robot* robot, const kinematics::RobotModel& model, const GripControllerConfig& config,
         const planning::GripMotion& motion)
      : robot_(robot), model_(model), config_(config), motion_(motion) {
    period_ = robot->ControlPeriod();
    commanded_ = robot->ReadArms().position_rad;
  }

  GripOutcome Run() {
    const planning::GripMotion& m = motion_;
    bool ok = Segment("settle", m.stowed, config_.hold_time_s) &&
              Segment("turn", m.turned, config_.posture_time_s) &&
              Segment("above", m.above, config_.posture_time_s) &&
              Segment("open", m.open, config_.posture_time_s) && Close() &&
              Segment("squeeze", squeeze_, config_.posture_time_s) &&
              Segment("hold", squeeze_, config_.hold_time_s);
    if (ok) {
      const ArmState state = robot_->ReadArms();
      for (int side = 0; side < 2; ++side) {
        out_.squeeze_force_n[side] = Push(side, state);
        squeeze_tip_z_[side] = MeasuredTip(side, state).z();
      }
      lift_started_ = true;
      ok = PlanLift() && Segment("lift", lifted_, config_.posture_time_s) &&
           Segment("hold lifted", lifted_, config_.hold_time_s) && CheckLifted();
      // Weighed: squeeze for the measured weight (or harder, a hand at the limit of
      // friction), hold, and judge the lift again.
      while (ok && NeedsHarderSqueeze()) {
        ok = SqueezeHarder("weigh", true) &&
             Segment("hold squeezed", lifted_, config_.hold_time_s) && CheckLifted();
      }
    }
    if (ok) {
      const double carry_m = m.config.carry_m;
      const double carry_time = 1.875 * std::abs(carry_m) / config_.carry_speed_m_s;
      ok = Segment("carry", lifted_, std::max(carry_time, period_), carry_m, true) &&
           Segment("hold carried", lifted_, config_.hold_time_s, 0.0, true);
      out_.carried = ok;
    }
    if (ok) {
      out_.failure = GripFailure::kNone;
      out_.phase = "hold carried";
    } else if (out_.failure != GripFailure::kStopped) {
      Release();
    }
    return out_;
  }

  // Back to the stowed posture from wherever the arms are.
  bool Stow() {
    return Segment("stow", kinematics::StowedPosture(), config_.posture_time_s) &&
           Segment("hold stowed", kinematics::StowedPosture(), config_.hold_time_s);
  }

 private:
  const kinematics::LegModel& Leg(int side) const {
    return model_.legs[side == 0 ? model_.left_hand : model_.right_hand];
  }
  const Eigen::Vector3d& PushDirection(int side) const {
    return side == 0 ? motion_.push_left_B : motion_.push_right_B;
  }
  double Yaw(int side) const { return side == 0 ? motion_.yaw_left_rad : motion_.yaw_right_rad; }

  // Where the tip is by its joints' measured angles (in B).
  Eigen::Vector3d MeasuredTip(int side, const ArmState& state) const {
    return kinematics::ForwardKinematics(Leg(side), Side(state.position_rad, side)).translation();
  }

  Eigen::Vector3d Force(int side, const ArmState& state) const {
    return SensedTipForce(Leg(side), Side(state.position_rad, side), Side(state.effort_nm, side));
  }
  double Push(int side, const ArmState& state) const {
    return Force(side, state).dot(PushDirection(side));
  }

  bool Fail(GripFailure failure, const std::string& phase, const std::string& message) {
    out_.failure = failure;
    out_.phase = phase;
    out_.message = message;
    return false;
  }

  // One control cycle with these targets; false when the robot stopped.
  bool Tick(const kinematics::ArmPosture& targets, const std::string& phase) {
    robot_->SetArmTargets(targets);
    ++out_.cycles;
    out_.duration_s += period_;
    if (robot_->Cycle()) return true;
    robot_->SetBaseVelocity(0.0, 0.0);
    return Fail(GripFailure::kStopped, phase, "the robot stopped");
  }

  // Moves the commanded posture to `to` over `duration_s` (the base forward by carry_m along a
  // minimum-jerk profile), watching the grip each cycle when `holding`.
  bool Segment(const std::string& phase, const kinematics::ArmPosture& to, double duration_s,
               double carry_m = 0.0, bool holding = false) {
    const kinematics::ArmPosture from = commanded_;
    const int cycles = std::max(1, static_cast<int>(std::lround(duration_s / period_)));
    for (int i = 1; i <= cycles; ++i) {
      const double s0 = static_cast<double>(i - 1) / cycles, s = static_cast<double>(i) / cycles;
      if (carry_m != 0.0) {
        robot_->SetBaseVelocity(carry_m * (MinimumJerk(s) - MinimumJerk(s0)) / period_, 0.0);
      }
      // A holding segment holds `to` (a squeeze raised part-way takes effect at once).
      commanded_ = holding ? to : Lerp(from, to, Smooth(s));
      if (!Tick(commanded_, phase)) return false;
      if (holding && !Held(phase)) {
        robot_->SetBaseVelocity(0.0, 0.0);
        return false;
      }
    }
    if (carry_m != 0.0) robot_->SetBaseVelocity(0.0, 0.0);
    commanded_ = to;
    return true;
  }

  // The guarded close: each hand from the open posture along its push until it feels its face
  // (contact_force_n), up to reach_past_m past where the map has it; then the squeeze targets.
  bool Close() {
    std::array<bool, 2> touched{false, false};
    std::array<double, 2> travelled{0.0, 0.0};
    std::array<Eigen::Vector3d, 2> open_tip;
    for (int side = 0; side < 2; ++side) {
      open_tip[side] = (side == 0 ? motion_.tip_left_B : motion_.tip_right_B) -
                       motion_.open_clearance_m * PushDirection(side);
      contact_tip_[side] = open_tip[side];
    }
    const double limit = motion_.open_clearance_m + motion_.reach_past_m;
    const double step = motion_.config.close_speed_m_s * period_;
    kinematics::ArmPosture target = commanded_;
    const size_t window =
        1 + static_cast<size_t>(std::max(1.0, std::round(config_.contact_window_s / period_)));
    std::array<std::vector<double>, 2> recent;
    std::array<int, 2> rising{0, 0};
    std::array<std::array<double, 4>, 2> first_q{};
    std::array<double, 2> first_travel{0.0, 0.0};
    std::array<Eigen::Vector3d, 2> first_tip;
    // The first window of closing is the hand getting up to speed (its damping's push rises
    // from nothing): no contact is sensed, nor is it taken for the baseline.
    size_t starting = window;
    while (!(touched[0] && touched[1])) {
      for (int side = 0; side < 2; ++side) {
        if (touched[side]) continue;
        if (travelled[side] + step > limit) {
          commanded_ = target;
          return Fail(GripFailure::kNoFace, "close",
                      std::string("the ") + HandName(side) + " hand found no face within " +
                          Mm(motion_.reach_past_m) + " past where the map has it");
        }
        travelled[side] += step;
        const Eigen::Vector3d tip = open_tip[side] + travelled[side] * PushDirection(side);
        std::array<double, 4>& q = Side(target, side);
        if (!planning::NearestLegIk(Leg(side), tip, Yaw(side), q, &q)) {
          commanded_ = target;
          return Fail(GripFailure::kCloseLimit, "close",
                      std::string("the ") + HandName(side) +
                          " hand reached its limit without finding its face");
        }
        contact_tip_[side] = tip;
      }
      commanded_ = target;
      if (!Tick(target, "close")) return false;
      const ArmState state = robot_->ReadArms();
      // A hand moving freely pushes on nothing but its own damping, which drifts slowly as
      // the arm turns; its face shows as a rise over the median push of the window before,
      // lasting contact_cycles cycles. (A late or lost cycle on a serial link makes the
      // hand stop and then catch up: one cycle's spike, which a face does not make.)
      if (starting > 0) {
        --starting;
        continue;
      }
      for (int side = 0; side < 2; ++side) {
        if (touched[side]) continue;
        const double push = Push(side, state);
        if (recent[side].size() == window) {
          std::vector<double> sorted = recent[side];
          std::nth_element(sorted.begin(), sorted.begin() + window / 2, sorted.end());
          const double baseline = sorted[window / 2];
          rising[side] = push - baseline > motion_.config.contact_force_n ? rising[side] + 1 : 0;
          // Where the rise began is where the face is: the squeeze starts from there.
          if (rising[side] == 1) {
            first_q[side] = Side(target, side);
            first_travel[side] = travelled[side];
            first_tip[side] = contact_tip_[side];
          }
          if (rising[side] >= config_.contact_cycles) {
            touched[side] = true;
            Side(target, side) = first_q[side];
            travelled[side] = first_travel[side];
            contact_tip_[side] = first_tip[side];
          }
        }
        // The window holds the pushes before the rise began.
        if (rising[side] == 0) {
          recent[side].push_back(push);
          if (recent[side].size() > window) recent[side].erase(recent[side].begin());
        }
      }
    }
    out_.contact_travel_m = {travelled[0] - motion_.open_clearance_m,
                             travelled[1] - motion_.open_clearance_m};
    for (int side = 0; side < 2; ++side) {
      Side(squeeze_, side) = planning::SqueezeTargets(
          Leg(side), Side(target, side), PushDirection(side), motion_.config.squeeze_force_n,
          motion_.config.servo_stiffness_nm_per_rad);
    }
    return true;
  }

  // The lift's targets: the tips up from where they met their faces, pressing as in the squeeze.
  bool PlanLift() {
    squeeze_n_ = motion_.config.squeeze_force_n;
    out_.commanded_squeeze_n = squeeze_n_;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d up = contact_tip_[side] + Eigen::Vector3d(0.0, 0.0, motion_.lift_m);
      std::array<double, 4>& q = lift_q_[side];
      q = Side(squeeze_, side);
      if (!planning::NearestLegIk(Leg(side), up, Yaw(side), q, &q)) {
        return Fail(GripFailure::kLiftUnreachable, "lift",
                    std::string("the ") + HandName(side) + " hand cannot rise " +
                        Mm(motion_.lift_m) + " from where it met its face");
      }
      Side(lifted_, side) = planning::SqueezeTargets(Leg(side), q, PushDirection(side), squeeze_n_,
                                                     motion_.config.servo_stiffness_nm_per_rad);
    }
    return true;
  }

  // Each hand's push the measured weight needs: its half, over the believed friction with
  // the safety factor.
  double NeededSqueeze() const {
    return 0.5 * std::max(out_.lift_load_n, 0.0) * config_.friction_safety /
           config_.friction_coefficient;
  }

  // The weaker hand's sensed push (N).
  double SensedSqueeze(const ArmState& state) const {
    return std::max(std::min(Push(0, state), Push(1, state)), 1e-6);
  }

  // After a good lift (no hand at the limit of friction): the hands push less than the
  // measured weight needs with the safety factor.
  bool NeedsHarderSqueeze() const {
    return NeededSqueeze() > 1.05 * SensedSqueeze(robot_->ReadArms());  // 5 %: the load's noise
  }

  // Squeezes harder: for the measured weight, and at least resqueeze_factor times harder
  // when a hand is at the limit of friction; the lifted targets are raised in place. Fails
  // (too_heavy when `weighing` after the lift, slipping while carrying) after max_resqueezes, or
  // when the efforts the new squeeze predicts (the measured ones plus J^T of the added push) pass
  // saturated_fraction of the limit.
  bool SqueezeHarder(const std::string& phase, bool weighing) {
    const ArmState state = robot_->ReadArms();
    // The commanded push scaled by what the weight needs over what the hands push now.
    const double sensed = SensedSqueeze(state);
    double factor = std::max(NeededSqueeze() / sensed, 1.0);
    if (AtFrictionLimit(0, state) || AtFrictionLimit(1, state)) {
      factor = std::max(factor, config_.resqueeze_factor);
    }
    const double force = factor * squeeze_n_;
    const GripFailure failure = weighing ? GripFailure::kTooHeavy : GripFailure::kSlipping;
    char why[160];
    std::snprintf(why, sizeof why,
                  "the hands push %.1f N, %.1f N needed for %.2f kg at friction %.2f", sensed,
                  factor * sensed, out_.measured_mass_kg, config_.friction_coefficient);
    if (out_.resqueezes >= config_.max_resqueezes) {
      return Fail(weighing ? GripFailure::kNotLifted : GripFailure::kSlipping, phase,
                  std::string(weighing ? "the grip is too light for the measured weight: "
                                       : "the object slipped: ") +
                      why + ", squeezed harder " + std::to_string(out_.resqueezes) +
                      " times already");
    }
    const double limit = config_.saturated_fraction * config_.effort_limit_nm;
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector4d added =
          planning::TipJacobian(Leg(side), Side(state.position_rad, side)).transpose() *
          ((factor - 1.0) * Push(side, state) * PushDirection(side));
      for (int j = 0; j < 4; ++j) {
        const double predicted = std::abs(Side(state.effort_nm, side)[j] + added[j]);
        if (predicted > limit) {
          return Fail(failure, phase,
                      std::string(weighing ? "too heavy for the arms: " : "the object slipped: ") +
                          why + ", and the " + HandName(side) + " arm's joint " +
                          std::to_string(j) + " would need " + Newtons(predicted) + " m of its " +
                          Newtons(config_.effort_limit_nm) + " m");
        }
      }
    }
    squeeze_n_ = force;
    ++out_.resqueezes;
    out_.commanded_squeeze_n = force;
    for (int side = 0; side < 2; ++side) {
      Side(lifted_, side) =
          planning::SqueezeTargets(Leg(side), lift_q_[side], PushDirection(side), force,
                                   motion_.config.servo_stiffness_nm_per_rad);
    }
    for (int side = 0; side < 2; ++side) slipping_s_[side] = 0.0;
    return true;
  }

  // After the lift: both hands rose (by their joints' measured angles), they bear the
  // object's weight, within friction.
  bool CheckLifted() {
    const ArmState state = robot_->ReadArms();
    double load = 0.0;
    for (int side = 0; side < 2; ++side) load += Force(side, state).z();
    out_.lift_load_n = load;
    out_.measured_mass_kg = std::max(0.0, load) / kGravity;
    double saturated = 0.0;  // the largest effort as a fraction of the limit
    int saturated_joint = -1, saturated_side = 0;
    for (int side = 0; side < 2; ++side) {
      out_.lift_rise_m[side] = MeasuredTip(side, state).z() - squeeze_tip_z_[side];
      for (int j = 0; j < 4; ++j) {
        const double f = std::abs(Side(state.effort_nm, side)[j]) / config_.effort_limit_nm;
        if (f > saturated) saturated = f, saturated_joint = j, saturated_side = side;
      }
    }
    char text[200];
    std::snprintf(text, sizeof text,
                  "hands rose %.0f / %.0f mm of %.0f (at least %.0f), bear %.1f N (%.2f kg), "
                  "efforts at most %.0f %% of the limit",
                  1e3 * out_.lift_rise_m[0], 1e3 * out_.lift_rise_m[1], 1e3 * motion_.lift_m,
                  1e3 * config_.min_rise_fraction * motion_.lift_m, load, out_.measured_mass_kg,
                  100.0 * saturated);
    out_.lift_judgement = text;
    const double rise = std::min(out_.lift_rise_m[0], out_.lift_rise_m[1]);
    if (rise < config_.min_rise_fraction * motion_.lift_m) {
      if (saturated >= config_.saturated_fraction) {
        return Fail(GripFailure::kTooHeavy, "lift",
                    "too heavy for the arms: " + out_.lift_judgement + "; the " +
                        HandName(saturated_side) + " arm's joint " +
                        std::to_string(saturated_joint) + " at its limit");
      }
      return Fail(GripFailure::kNotLifted, "lift",
                  "the object was not lifted: " + out_.lift_judgement);
    }
    if (load < config_.min_lift_load_n) {
      return Fail(GripFailure::kNotLifted, "lift",
                  "the object was not lifted: the hands bear " + Newtons(load) + " (at least " +
                      Newtons(config_.min_lift_load_n) + " when holding)");
    }
    // A hand at or near the limit of friction after the lift has slid up its face, or may
    // have: the hands' rise then says nothing of the object's. Not lifted (squeezing harder
    // now would hold the object wherever it is, perhaps still on the floor: a false carry,
    // found so).
    for (int side = 0; side < 2; ++side) {
      if (AtFrictionLimit(side, state, config_.lift_friction_margin)) {
        return Fail(GripFailure::kNotLifted, "lift",
                    std::string("the object was not lifted: the ") + HandName(side) +
                        " hand's grip is at or near the limit of friction (it may have slid)");
      }
    }
    out_.lifted = true;
    return true;
  }

  // The weight a hand bears is friction on its face: more than friction_coefficient times
  // its push, and the object slides down. (Only the vertical share counts: a hand pressing
  // near an edge of its face, or on a face not square to its push, also feels horizontal
  // force that the object's geometry holds, not friction.)
  // With a margin above 1: within friction_coefficient / margin of it.
  bool AtFrictionLimit(int side, const ArmState& state, double margin = 1.0) const {
    const Eigen::Vector3d f = Force(side, state);
    const double push = f.dot(PushDirection(side));
    return std::abs(f.z()) > config_.friction_coefficient / margin * std::max(push, 0.0);
  }

  // While holding: each hand still pushes and within friction, and the load stays. A fault
  // counts when it lasts fault_time_s.
  bool Held(const std::string& phase) {
    const ArmState state = robot_->ReadArms();
    const auto lasting = [&](bool fault, double* seconds) {
      *seconds = fault ? *seconds + period_ : 0.0;
      return *seconds > config_.fault_time_s;
    };
    double load = 0.0;
    for (int side = 0; side < 2; ++side) {
      load += Force(side, state).z();
      const double push = Push(side, state);
      if (lasting(push < config_.lost_push_fraction * motion_.config.squeeze_force_n,
                  &lost_s_[side])) {
        return Fail(GripFailure::kLostContact, phase,
                    std::string("the object slipped: the ") + HandName(side) +
                        " hand lost its face (push " + Newtons(push) + ")");
      }
      if (lasting(AtFrictionLimit(side, state), &slipping_s_[side])) {
        // Felt slipping: squeeze harder while the efforts allow, else set it down.
        if (!SqueezeHarder(phase, false)) {
          out_.message = std::string("the ") + HandName(side) +
                         " hand's grip reached the limit of friction; " + out_.message;
          return false;
        }
      }
    }
    if (lasting(load < config_.drop_fraction * out_.lift_load_n, &dropping_s_)) {
      return Fail(GripFailure::kDropped, phase,
                  "the object slipped: the hands' load fell to " + Newtons(load) + " from " +
                      Newtons(out_.lift_load_n));
    }
    return true;
  }

  // Let go and stow the arms: set the object down (once the lift began: the hands back to
  // where they squeezed it), open, up, fold.
  void Release() {
    const GripOutcome failed = out_;
    const planning::GripMotion& m = motion_;
    const bool down = !lift_started_ || Segment("set down", squeeze_, config_.posture_time_s);
    const bool stowed = down && Segment("release", m.open, config_.posture_time_s) &&
                        Segment("raise", m.above, config_.posture_time_s) &&
                        Segment("fold", m.turned, config_.posture_time_s) && Stow();
    const int cycles = out_.cycles;
    const double duration = out_.duration_s;
    out_ = failed;  // the failure stays the first one
    out_.cycles = cycles;
    out_.duration_s = duration;
    out_.arms_stowed = stowed;
  }

  Robot* robot_;
  const kinematics::RobotModel& model_;
  const GripControllerConfig& config_;
  const planning::GripMotion& motion_;
  double period_ = 0.01;
  GripOutcome out_;
  kinematics::ArmPosture commanded_;
  std::array<Eigen::Vector3d, 2> contact_tip_;
  kinematics::ArmPosture squeeze_, lifted_;
  std::array<std::array<double, 4>, 2> lift_q_{};  // each arm lifted, before the squeeze's offset
  double squeeze_n_ = 0.0;                         // each hand's commanded push
  std::array<double, 2> squeeze_tip_z_{0.0, 0.0};  // each tip's measured height at the squeeze
  bool lift_started_ = false;
  std::array<double, 2> lost_s_{0.0, 0.0}, slipping_s_{0.0, 0.0};
  double dropping_s_ = 0.0;
};

}  // namespace

void ValidateConfig(const GripControllerConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("grip controller: " + field + " must be " + range);
  };
  if (!(c.posture_time_s > 0.0 && c.posture_time_s <= 10.0)) fail("posture_time_s", "in (0, 10]");
  if (!(c.hold_time_s >= 0.0 && c.hold_time_s <= 10.0)) fail("hold_time_s", "in [0, 10]");
  if (!(c.carry_speed_m_s > 0.0 && c.carry_speed_m_s <= 2.0)) fail("carry_speed_m_s", "in (0, 2]");
  if (!(c.friction_coefficient > 0.0 && c.friction_coefficient <= 2.0))
    fail("friction_coefficient", "in (0, 2]");
  if (!(c.lift_friction_margin >= 1.0 && c.lift_friction_margin <= 3.0))
    fail("lift_friction_margin", "in [1, 3]");
  if (!(c.min_lift_load_n >= 0.0 && c.min_lift_load_n <= 1000.0))
    fail("min_lift_load_n", "in [0, 1000]");
  if (!(c.min_rise_fraction >= 0.0 && c.min_rise_fraction <= 1.0))
    fail("min_rise_fraction", "in [0, 1]");
  if (!(c.effort_limit_nm > 0.0 && c.effort_limit_nm <= 1000.0))
    fail("effort_limit_nm", "in (0, 1000]");
  if (!(c.saturated_fraction > 0.0 && c.saturated_fraction <= 1.0))
    fail("saturated_fraction", "in (0, 1]");
  if (!(c.friction_safety >= 1.0 && c.friction_safety <= 10.0))
    fail("friction_safety", "in [1, 10]");
  if (!(c.resqueeze_factor > 1.0 && c.resqueeze_factor <= 4.0))
    fail("resqueeze_factor", "in (1, 4]");
  if (c.max_resqueezes < 0 || c.max_resqueezes > 10) fail("max_resqueezes", "in [0, 10]");
  if (!(c.lost_push_fraction >= 0.0 && c.lost_push_fraction < 1.0))
    fail("lost_push_fraction", "in [0, 1)");
  if (!(c.drop_fraction >= 0.0 && c.drop_fraction < 1.0)) fail("drop_fraction", "in [0, 1)");
  if (!(c.fault_time_s >= 0.0 && c.fault_time_s <= 1.0)) fail("fault_time_s", "in [0, 1]");
  if (!(c.contact_window_s > 0.0 && c.contact_window_s <= 1.0))
    fail("contact_window_s", "in (0, 1]");
  if (!(c.contact_cycles >= 1 && c.contact_cycles <= 20)) fail("contact_cycles", "in 1..20");
  if (!(c.stowed_tolerance_rad > 0.0 && c.stowed_tolerance_rad <= 0.5))
    fail("stowed_tolerance_rad", "in (0, 0.5]");
}

std::string to_string(GripFailure failure) {
  switch (failure) {
    case GripFailure::kStopped:
      return "stopped";
    case GripFailure::kNoFace:
      return "no_face";
    case GripFailure::kCloseLimit:
      return "close_limit";
    case GripFailure::kLiftUnreachable:
      return "lift_unreachable";
    case GripFailure::kNotLifted:
      return "not_lifted";
    case GripFailure::kTooHeavy:
      return "too_heavy";
    case GripFailure::kLostContact:
      return "lost_contact";
    case GripFailure::kSlipping:
      return "slipping";
    case GripFailure::kDropped:
      return "dropped";
    case GripFailure::kNone:
      return "none";
  }
  return "unknown";
}

Eigen::Vector3d SensedTipForce(const kinematics::LegModel& leg, const std::array<double, 4>& q,
                               const std::array<double, 4>& effort_nm) {
  const Eigen::Matrix<double, 3, 4> J = planning::TipJacobian(leg, q);
  const Eigen::Vector4d tau(effort_nm[0], effort_nm[1], effort_nm[2], effort_nm[3]);
  // tau = J^T F: F = (J J^T)^-1 J tau, the least-squares force.
  return (J * J.transpose()).ldlt().solve(J * tau);
}

GripController::GripController(Robot* robot, const kinematics::RobotModel& model,
                               const GripControllerConfig& config)
    : robot_(robot), model_(model), config_(config) {
  ValidateConfig(config);
  if (model.left_hand < 0 || model.right_hand < 0) {
    throw InputError("grip controller: the robot has no hands");
  }
}

GripOutcome GripController::Run(const planning::GripMotion& motion) {
  Runner runner(robot_, model_, config_, motion);
  return runner.Run();
}

bool GripController::Stow() {
  if (ArmsStowed()) return true;
  planning::GripMotion none;
  Runner runner(robot_, model_, config_, none);
  return runner.Stow() && ArmsStowed();
}

bool GripController::ArmsStowed() const {
  const ArmState state = robot_->ReadArms();
  const kinematics::ArmPosture stowed = kinematics::StowedPosture();
  for (int j = 0; j < 4; ++j) {
    if (std::abs(state.position_rad.left[j] - stowed.left[j]) > config_.stowed_tolerance_rad ||
        std::abs(state.position_rad.right[j] - stowed.right[j]) > config_.stowed_tolerance_rad) {
      return false;
    }
  }
  return true;
}

}  // namespace planegrip::mission
