#pragma once

#include <cmath>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/mission/mission.hpp"

namespace planegrip::mission {

/// The faces whose plane-centre errors a trial records (the paper's Fig. 13), and the views.
inline const std::array<const char*, 3> kTrialFaces{"front", "left", "right"};
inline const std::array<const char*, 3> kTrialViews{"O", "P", "Q"};

/// A face of the true object, for the plane-centre errors: its outward normal and centre, W.
struct TrueFace {
  std::string name;
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
};

/// One run of a trial series, as runs.csv holds it. Errors in millimetres and degrees.
struct TrialRecord {
  int run = 0;
  unsigned seed = 0;
  std::string terminal_state;
  bool success = false;  ///< the mission ended carried, and the simulator's judge agrees
  /// The mission ended carried, but the judge saw the object slip or fall: a wrong grip
  /// the robot's senses missed.
  bool false_carry = false;
  bool reached_grip_pose = false;  ///< drove to R and tried to grip
  double width_error_mm = 0.0;     ///< estimated (first view) minus true
  double height_error_mm = 0.0;
  double observation_p_error_mm = 0.0;  ///< believed vs true robot position at P
  double observation_q_error_mm = 0.0;  ///< and at Q
  double grip_position_error_mm = 0.0;  ///< believed vs true robot position at R
  double lift_clearance_mm = 0.0;       ///< the object's lowest point when the carry began (judge)
  double squeeze_force_n = 0.0;         ///< the mean of the two hands' normal forces then (judge)
  /// The distance from the centre of the plane detected in each view to the true face's
  /// centre, [face][view] in kTrialFaces x kTrialViews order; NaN where not detected.
  std::array<std::array<double, 3>, 3> plane_centre_error_mm{};
  double compute_ms = 0.0;
  /// The chosen pair's friction margin (the angle left inside the cones, deg); NaN without
  /// a grip plan.
  double friction_margin_deg = std::nan("");
  /// The robot's own word on its lift (NaN where it did not lift): the mass its hands
  /// measured, and the lower of the two hands' rises by their joints' angles.
  double measured_mass_kg = std::nan("");
  double lift_rise_mm = std::nan("");
  /// The planned squeeze line's distance from the estimated centre of mass (NaN without a
  /// grip plan, or when the mission does not grip through the centre).
  double squeeze_line_offset_mm = std::nan("");
};

/// What the simulator knows of one run.
struct TrialTruth {
  double width_m = 0.0, height_m = 0.0;  ///< the object's, as the first view should see it
  std::vector<Pose2> view_poses;         ///< where the robot truly was at each view
  Pose2 grip_pose;                       ///< and when it arrived at the grip pose
  std::vector<TrueFace> faces;
  bool carried = false;           ///< the physics judge: held over the carry
  double lift_clearance_m = 0.0;  ///< the judge's clearance when the carry began
  double squeeze_force_n = 0.0;   ///< the hands' mean normal force then
};

/// The record of one mission run, given what the simulator knows. A view's plane matches a
/// true face when their normals agree within 20 deg and its centre is within 0.1 m of the
/// face's plane; the nearest centre wins.
TrialRecord MakeTrialRecord(int run, unsigned seed, const MissionReport& report,
                            const TrialTruth& truth);

/// The seed of run i of a series started with seed K (distinct, reproducible).
unsigned TrialSeed(unsigned base_seed, int run);

/// Runs i of n with i % shards == shard: the slice of a cluster's array job.
std::vector<int> ShardRuns(int runs, int shard, int shards);

struct MeanStd {
  double mean = 0.0, std = 0.0;
  int count = 0;
};
MeanStd Stats(const std::vector<double>& values);

struct TrialSummary {
  int runs = 0;
  int successes = 0;
  int false_carries = 0;  ///< runs the mission believed carried that the judge did not
  int reached_grip_pose = 0;
  MeanStd width_error_mm, height_error_mm, observation_p_error_mm, observation_q_error_mm,
      grip_position_error_mm, lift_clearance_mm, squeeze_force_n, compute_ms,
      friction_margin_deg;                                      ///< over the runs with a grip plan
  std::array<std::array<MeanStd, 3>, 3> plane_centre_error_mm;  ///< [face][view]
  std::vector<std::pair<std::string, int>> terminal_states;     ///< each state and its count
};
/// Over the runs that measured the object (width and height) or reached the poses.
TrialSummary Summarize(const std::vector<TrialRecord>& records);

}  // namespace planegrip::mission
