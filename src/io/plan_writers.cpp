#include "planegrip/io/plan_writers.hpp"

#include <cmath>

namespace planegrip::io {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

nlohmann::json Point(const Eigen::Vector2d& p) { return {{"x_m", p.x()}, {"y_m", p.y()}}; }
nlohmann::json Pose(const Pose2& pose) {
  return {{"x_m", pose.position_m.x()}, {"y_m", pose.position_m.y()},
          {"yaw_deg", pose.yaw_rad * kRadToDeg}};
}
nlohmann::json Check(const planning::ViewCheck& check) {
  return {{"ok", check.ok()},
          {"front_in_horizontal_fov", check.front_in_horizontal_fov},
          {"height_in_vertical_fov", check.height_in_vertical_fov},
          {"max_horizontal_angle_deg", check.max_horizontal_angle_rad * kRadToDeg},
          {"max_vertical_angle_deg", check.max_vertical_angle_rad * kRadToDeg}};
}

}  // namespace

nlohmann::json ObservationPlanToJson(const planning::ObservationPlan& plan) {
  nlohmann::json json = {{"status", planning::to_string(plan.status)},
                         {"message", plan.message},
                         {"W_m", plan.width_m},
                         {"H_o_m", plan.height_m}};
  if (plan.status == planning::ObservationStatus::kInvalidExtent ||
      plan.status == planning::ObservationStatus::kTopNeverInView) {
    return json;
  }
  json["D_b_m"] = plan.d_b_m;
  json["D_h_m"] = plan.d_h_m;
  json["D_t_m"] = std::isinf(plan.d_t_m) ? nlohmann::json(nullptr) : nlohmann::json(plan.d_t_m);
  json["D_t_is_lower_bound"] = plan.d_t_is_lower_bound;
  json["D_m"] = plan.d_m;
  json["fallback"] = plan.fallback;
  json["sensor_right"] = Point(plan.sensor_right_W);
  json["sensor_left"] = Point(plan.sensor_left_W);
  json["P"] = Pose(plan.right);
  json["Q"] = Pose(plan.left);
  json["checks"] = {{"P", Check(plan.check_right)}, {"Q", Check(plan.check_left)}};
  return json;
}

}  // namespace planegrip::io
