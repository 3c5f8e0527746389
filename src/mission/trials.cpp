#include "planegrip/mission/trials.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace planegrip::mission {

TrialRecord MakeTrialRecord(int run, unsigned seed, const MissionReport& report,
                            const TrialTruth& truth) {
  const std::vector<Pose2>& true_view_poses = truth.view_poses;
  const std::vector<TrueFace>& true_faces = truth.faces;
  TrialRecord r;
  r.run = run;
  r.seed = seed;
  r.terminal_state = to_string(report.state);
  r.success = report.state == MissionState::kCarried && truth.carried;
  r.false_carry = report.state == MissionState::kCarried && !truth.carried;
  r.reached_grip_pose =
      report.state == MissionState::kCarried || report.state == MissionState::kObjectSlipped ||
      report.state == MissionState::kNotLifted || report.state == MissionState::kTooHeavy ||
      report.state == MissionState::kNoContact;
  if (report.first_estimate.status == perception::ObjectStatus::kOk) {
    r.width_error_mm = 1e3 * (report.first_estimate.width_m - truth.width_m);
    r.height_error_mm = 1e3 * (report.first_estimate.height_m - truth.height_m);
  }
  for (size_t i = 0; i < report.views.size() && i < true_view_poses.size(); ++i) {
    const double error =
        1e3 * (report.views[i].pose_believed.position_m - true_view_poses[i].position_m).norm();
    if (report.views[i].name == "P") r.observation_p_error_mm = error;
    if (report.views[i].name == "Q") r.observation_q_error_mm = error;
  }
  if (r.reached_grip_pose) {
    r.grip_position_error_mm =
        1e3 * (report.grip_pose_believed.position_m - truth.grip_pose.position_m).norm();
  }
  if (r.reached_grip_pose) {
    r.lift_clearance_mm = 1e3 * truth.lift_clearance_m;
    r.squeeze_force_n = truth.squeeze_force_n;
  }
  for (auto& row : r.plane_centre_error_mm) row.fill(std::nan(""));
  for (size_t f = 0; f < kTrialFaces.size(); ++f) {
    const auto face = std::find_if(true_faces.begin(), true_faces.end(),
                                   [&](const TrueFace& t) { return t.name == kTrialFaces[f]; });
    if (face == true_faces.end()) continue;
    const Eigen::Vector3d n = face->normal_W.normalized();
    for (const ViewRecord& view : report.views) {
      const auto v = std::find(kTrialViews.begin(), kTrialViews.end(), view.name);
      if (v == kTrialViews.end()) continue;
      double best = std::numeric_limits<double>::infinity();
      for (const perception::WorldPlane& p : view.planes) {
        if (p.plane.normal.normalized().dot(n) < std::cos(20.0 * M_PI / 180.0)) continue;
        if (std::abs(n.dot(p.centroid_W - face->centre_W)) > 0.1) continue;
        best = std::min(best, 1e3 * (p.centroid_W - face->centre_W).norm());
      }
      if (std::isfinite(best)) r.plane_centre_error_mm[f][v - kTrialViews.begin()] = best;
    }
  }
  r.compute_ms = report.compute_ms;
  if (report.grip.status == planning::GripStatus::kOk) {
    r.friction_margin_deg = report.grip.friction.margin_rad * 180.0 / M_PI;
    r.squeeze_line_offset_mm = 1e3 * report.grip.squeeze_line_offset_m;  // NaN stays NaN
  }
  // The hands weighed the object once the lift was checked (lifted, or judged not to be).
  const mission::GripOutcome& m = report.manipulation;
  if (!m.lift_judgement.empty()) {
    r.measured_mass_kg = m.measured_mass_kg;
    r.lift_rise_mm = 1e3 * std::min(m.lift_rise_m[0], m.lift_rise_m[1]);
  }
  return r;
}

unsigned TrialSeed(unsigned base_seed, int run) {
  // A multiplicative hash of (base, run): distinct for distinct runs of a series.
  uint64_t x = (static_cast<uint64_t>(base_seed) << 32) ^ static_cast<uint64_t>(run);
  x ^= x >> 33, x *= 0xff51afd7ed558ccdULL, x ^= x >> 33, x *= 0xc4ceb9fe1a85ec53ULL, x ^= x >> 33;
  return static_cast<unsigned>(x & 0xffffffffu);
}

std::vector<int> ShardRuns(int runs, int shard, int shards) {
  std::vector<int> mine;
  for (int i = 0; i < runs; ++i) {
    if (i % shards == shard) mine.push_back(i);
  }
  return mine;
}

MeanStd Stats(const std::vector<double>& values) {
  MeanStd s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= values.size();
  for (double v : values) s.std += (v - s.mean) * (v - s.mean);
  s.std = values.size() > 1 ? std::sqrt(s.std / (values.size() - 1)) : 0.0;
  return s;
}

TrialSummary Summarize(const std::vector<TrialRecord>& records) {
  TrialSummary summary;
  summary.runs = static_cast<int>(records.size());
  std::vector<double> width, height, p, q, grip, lift, force, compute, margin;
  std::array<std::array<std::vector<double>, 3>, 3> centres;
  for (const TrialRecord& r : records) {
    summary.successes += r.success;
    summary.reached_grip_pose += r.reached_grip_pose;
    summary.false_carries += r.false_carry;
    compute.push_back(r.compute_ms);
    if (std::isfinite(r.friction_margin_deg)) margin.push_back(r.friction_margin_deg);
    auto state = std::find_if(summary.terminal_states.begin(), summary.terminal_states.end(),
                              [&](const auto& s) { return s.first == r.terminal_state; });
    if (state == summary.terminal_states.end()) {
      summary.terminal_states.push_back({r.terminal_state, 1});
    } else {
      ++state->second;
    }
    for (size_t f = 0; f < 3; ++f) {
      for (size_t v = 0; v < 3; ++v) {
        if (std::isfinite(r.plane_centre_error_mm[f][v]))
          centres[f][v].push_back(r.plane_centre_error_mm[f][v]);
      }
    }
    if (r.terminal_state == "no_object_in_view") continue;
    width.push_back(r.width_error_mm), height.push_back(r.height_error_mm);
    if (r.observation_p_error_mm > 0.0) p.push_back(r.observation_p_error_mm);
    if (r.observation_q_error_mm > 0.0) q.push_back(r.observation_q_error_mm);
    if (r.reached_grip_pose) {
      grip.push_back(r.grip_position_error_mm);
      lift.push_back(r.lift_clearance_mm);
      force.push_back(r.squeeze_force_n);
    }
  }
  std::sort(summary.terminal_states.begin(), summary.terminal_states.end());
  summary.lift_clearance_mm = Stats(lift);
  summary.squeeze_force_n = Stats(force);
  for (size_t f = 0; f < 3; ++f) {
    for (size_t v = 0; v < 3; ++v) summary.plane_centre_error_mm[f][v] = Stats(centres[f][v]);
  }
  summary.width_error_mm = Stats(width);
  summary.height_error_mm = Stats(height);
  summary.observation_p_error_mm = Stats(p);
  summary.observation_q_error_mm = Stats(q);
  summary.grip_position_error_mm = Stats(grip);
  summary.compute_ms = Stats(compute);
  summary.friction_margin_deg = Stats(margin);
  return summary;
}

}  // namespace planegrip::mission
