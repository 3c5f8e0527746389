#pragma once

#include <nlohmann/json.hpp>

#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/planning/observation_planner.hpp"

namespace planegrip::io {

/// A floor pose as {"x_m", "y_m", "yaw_deg"}.
nlohmann::json PoseToJson(const Pose2& pose);

/// The observation plan as JSON, lengths in metres and angles in degrees:
/// {"status", "message", "W_m", "H_o_m", "D_b_m", "D_h_m", "D_t_m" (null when infinite),
/// "D_t_is_lower_bound", "D_m", "fallback", "sensor_right": {"x_m", "y_m"}, "sensor_left",
/// "P": {"x_m", "y_m", "yaw_deg"}, "Q", "checks": {"P": {...}, "Q": {...}}}.
nlohmann::json ObservationPlanToJson(const planning::ObservationPlan& plan);

/// The grip plan as JSON: {"status", "message", "pair": [left face id, right face id],
/// "pose": {"x_m", "y_m", "yaw_deg"}, "movement_m", "turn_deg",
/// "joints_deg": {"left": [4], "right": [4]}, "candidates": [{"pair", "pose", "movement_m",
/// "feasible", "rejected_because"}], "pairs_rejected": [...]}.
nlohmann::json GripPlanToJson(const planning::GripPlan& plan,
                              const std::vector<planning::GripFace>& faces);

/// Planes from a planes.json that `planegrip detect` wrote (camera frame).
struct DetectedPlaneRecord {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset_m = 0.0;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  double area_m2 = 0.0;
  std::vector<Eigen::Vector3d> hull_m;
};
/// Throws InputError naming the file and the field when it is not such a file.
std::vector<DetectedPlaneRecord> ReadPlanesJson(const std::string& path);

}  // namespace planegrip::io
