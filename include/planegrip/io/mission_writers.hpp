#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "planegrip/mission/mission.hpp"

namespace planegrip::io {

/// What the simulator knows and the mission does not: for the report.
struct MissionTruth {
  double width_m = 0.0, height_m = 0.0;  ///< of the front face the robot starts facing
  std::vector<Pose2> view_poses;         ///< the true pose at each view
  Pose2 final_pose;
};

/// report.json: {"success", "terminal_state", "message", "phases": [{"name", "compute_ms",
/// "note"}], "object_estimate": {"width_m", "height_m" (the first view's, as the paper
/// measures them), "fused": {...}, "grip_faces_apart_m"}, "object_truth",
/// "views": [{"name", "pose_believed", "pose_true", "planes"}], "observation": {...},
/// "grip": {...}, "final_pose": {"believed", "true"}, "compute_ms"}.
nlohmann::json MissionReportToJson(const mission::MissionReport& report, const MissionTruth& truth);

}  // namespace planegrip::io
