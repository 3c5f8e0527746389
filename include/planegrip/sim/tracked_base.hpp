#pragma once

#include <random>
#include <string>

#include "planegrip/core/pose.hpp"

namespace planegrip::sim {

/// How a tracked base's true motion differs from the commanded one, per move (each a
/// standard deviation of a seeded normal distribution). Defaults give errors of the size
/// the paper reports for its robot: about 5-10 mm and under 1 deg per observation move.
struct SlipConfig {
  double distance_scale_sigma = 0.012;   ///< relative error of the distance driven
  double turn_scale_sigma = 0.004;       ///< relative error of each turn
  double drift_sigma_rad_per_m = 0.006;  ///< heading drift while driving straight, rad/m
  double turn_offset_sigma_rad = 0.002;  ///< a turn's error independent of its size
};

/// Throws InputError naming the field for a negative or non-finite sigma.
void ValidateConfig(const SlipConfig& config);

/// Every sigma of `slip` times k (trials --slip-scale k).
SlipConfig ScaledSlip(const SlipConfig& slip, double k);

/// What one move did: the commanded motion (the odometry's belief) and the true one.
struct MoveRecord {
  Pose2 commanded_from, commanded_to;  ///< believed, in W
  Pose2 true_from, true_to;            ///< what really happened, in W
  double first_turn_rad = 0.0, distance_m = 0.0, last_turn_rad = 0.0;  ///< as commanded
};

/// A tracked base moved turn-drive-turn to each target: it turns on the spot towards the
/// target, drives straight to it, and turns to the target heading. Odometry integrates the
/// commands, so the believed pose always equals the last target; the true pose slips.
class TrackedBase {
 public:
  TrackedBase(const Pose2& start, const SlipConfig& slip, unsigned seed);

  /// Moves to `target_believed` (a pose in the believed world). Returns both motions.
  MoveRecord MoveTo(const Pose2& target_believed);

  /// The base moved by other means (a velocity command in the physics): odometry now
  /// believes `believed`, and it truly is at `truth`.
  void Place(const Pose2& believed, const Pose2& truth) { believed_ = believed, true_ = truth; }
  const Pose2& believed() const { return believed_; }
  const Pose2& truth() const { return true_; }

 private:
  SlipConfig slip_;
  std::mt19937 rng_;
  Pose2 believed_, true_;
};

}  // namespace planegrip::sim
