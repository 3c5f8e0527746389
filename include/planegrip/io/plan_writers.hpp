#pragma once

#include <nlohmann/json.hpp>

#include "planegrip/planning/observation_planner.hpp"

namespace planegrip::io {

/// The observation plan as JSON, lengths in metres and angles in degrees:
/// {"status", "message", "W_m", "H_o_m", "D_b_m", "D_h_m", "D_t_m" (null when infinite),
/// "D_t_is_lower_bound", "D_m", "fallback", "sensor_right": {"x_m", "y_m"}, "sensor_left",
/// "P": {"x_m", "y_m", "yaw_deg"}, "Q", "checks": {"P": {...}, "Q": {...}}}.
nlohmann::json ObservationPlanToJson(const planning::ObservationPlan& plan);

}  // namespace planegrip::io
