#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "planegrip/mission/mission.hpp"
#include "planegrip/sim/grip_physics.hpp"

namespace planegrip::io {

/// What the simulator knows and the mission does not: for the report.
struct MissionTruth {
  double width_m = 0.0, height_m = 0.0;  ///< of the front face the robot starts facing
  std::vector<Pose2> view_poses;         ///< the true pose at each view
  Pose2 final_pose;  ///< where the robot truly was when it arrived at the grip pose
  const sim::PhysicsResult* physics = nullptr;  ///< the grip's physics run, if there was one
};

/// report.json: {"success", "terminal_state", "message", "phases": [{"name", "compute_ms",
/// "note"}], "object_estimate": {"width_m", "height_m" (the first view's, as the paper
/// measures them), "fused": {...}, "grip_faces_apart_m"}, "object_truth",
/// "views": [{"name", "pose_believed", "pose_true", "planes"}], "observation": {...},
/// "grip": {...}, "motion": {...}, "manipulation": {...}, "physics": {...}, "arms_stowed",
/// "final_pose": {"believed", "true"}, "compute_ms"}.
nlohmann::json MissionReportToJson(const mission::MissionReport& report, const MissionTruth& truth);
/// The same as a host that knows no truth writes it (over the link): no "object_truth".
nlohmann::json MissionReportToJson(const mission::MissionReport& report);

/// The physics run, one row per trace sample: t_s, the object's centre, the tips,
/// the clearance, the distance off the hands' line and the hands' forces.
void WritePhysicsTraceCsv(const std::string& path, const sim::PhysicsResult& physics);

/// The fused planes as a PLY mesh: each plane's outline a polygon, coloured by plane.
void WriteWorldPlanesPly(const std::string& path,
                         const std::vector<perception::WorldPlane>& planes);

}  // namespace planegrip::io
