#include "planegrip/sim/tracked_base.hpp"

#include <cmath>

#include "planegrip/core/error.hpp"

namespace planegrip::sim {

void ValidateConfig(const SlipConfig& c) {
  for (const auto& [name, value] :
       {std::make_pair("distance_scale_sigma", c.distance_scale_sigma),
        std::make_pair("turn_scale_sigma", c.turn_scale_sigma),
        std::make_pair("drift_sigma_rad_per_m", c.drift_sigma_rad_per_m),
        std::make_pair("turn_offset_sigma_rad", c.turn_offset_sigma_rad)}) {
    if (!(value >= 0.0 && std::isfinite(value))) {
      throw InputError(std::string("slip: ") + name + " must be >= 0 and finite");
    }
  }
}

SlipConfig ScaledSlip(const SlipConfig& slip, double k) {
  SlipConfig scaled = slip;
  scaled.distance_scale_sigma *= k;
  scaled.turn_scale_sigma *= k;
  scaled.drift_sigma_rad_per_m *= k;
  scaled.turn_offset_sigma_rad *= k;
  return scaled;
}

TrackedBase::TrackedBase(const Pose2& start, const SlipConfig& slip, unsigned seed)
    : slip_(slip), rng_(seed), believed_(start), true_(start) {
  ValidateConfig(slip_);
}

MoveRecord TrackedBase::MoveTo(const Pose2& target) {
  MoveRecord record;
  record.commanded_from = believed_;
  record.commanded_to = target;
  record.true_from = true_;
  // The command, as the robot plans it in its believed world.
  const Eigen::Vector2d delta = target.position_m - believed_.position_m;
  record.distance_m = delta.norm();
  const double heading =
      record.distance_m > 1e-9 ? std::atan2(delta.y(), delta.x()) : believed_.yaw_rad;
  record.first_turn_rad = WrapAngle(heading - believed_.yaw_rad);
  record.last_turn_rad = WrapAngle(target.yaw_rad - heading);
  // Executed with slip.
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto turn = [&](double angle) {
    return angle * (1.0 + slip_.turn_scale_sigma * gauss(rng_)) +
           (angle != 0.0 ? slip_.turn_offset_sigma_rad * gauss(rng_) : 0.0);
  };
  double yaw = true_.yaw_rad + turn(record.first_turn_rad);
  const double driven = record.distance_m * (1.0 + slip_.distance_scale_sigma * gauss(rng_));
  // A constant drift rate along the way: the path is an arc; integrate it in small steps.
  const double drift = slip_.drift_sigma_rad_per_m * gauss(rng_);
  Eigen::Vector2d position = true_.position_m;
  constexpr int kSteps = 50;
  for (int i = 0; i < kSteps; ++i) {
    const double step = driven / kSteps;
    yaw += 0.5 * drift * step;
    position += step * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    yaw += 0.5 * drift * step;
  }
  yaw += turn(record.last_turn_rad);
  true_ = {position, WrapAngle(yaw)};
  believed_ = target;
  record.true_to = true_;
  return record;
}

}  // namespace planegrip::sim
