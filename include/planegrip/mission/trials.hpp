#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/mission/mission.hpp"

namespace planegrip::mission {

/// One run of a trial series, as runs.csv holds it. Errors in millimetres and degrees.
struct TrialRecord {
  int run = 0;
  unsigned seed = 0;
  std::string terminal_state;
  bool success = false;             ///< gripped and carried (needs physics: false for now)
  bool reached_grip_pose = false;
  double width_error_mm = 0.0;      ///< estimated (first view) minus true
  double height_error_mm = 0.0;
  double observation_p_error_mm = 0.0;  ///< believed vs true robot position at P
  double observation_q_error_mm = 0.0;  ///< and at Q
  double grip_position_error_mm = 0.0;  ///< believed vs true robot position at R
  double compute_ms = 0.0;
};

/// The record of one mission run, given what the simulator knows.
TrialRecord MakeTrialRecord(int run, unsigned seed, const MissionReport& report,
                            double true_width_m, double true_height_m,
                            const std::vector<Pose2>& true_view_poses, const Pose2& true_final);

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
  int reached_grip_pose = 0;
  MeanStd width_error_mm, height_error_mm, observation_p_error_mm, observation_q_error_mm,
      grip_position_error_mm, compute_ms;
};
/// Over the runs that measured the object (width and height) or reached the poses.
TrialSummary Summarize(const std::vector<TrialRecord>& records);

}  // namespace planegrip::mission
