#include "planegrip/io/plan_writers.hpp"

#include <cmath>
#include <fstream>

#include "planegrip/core/error.hpp"
#include "planegrip/io/file_bytes.hpp"

namespace planegrip::io {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

nlohmann::json Point(const Eigen::Vector2d& p) { return {{"x_m", p.x()}, {"y_m", p.y()}}; }
nlohmann::json Check(const planning::ViewCheck& check) {
  return {{"ok", check.ok()},
          {"front_in_horizontal_fov", check.front_in_horizontal_fov},
          {"height_in_vertical_fov", check.height_in_vertical_fov},
          {"max_horizontal_angle_deg", check.max_horizontal_angle_rad * kRadToDeg},
          {"max_vertical_angle_deg", check.max_vertical_angle_rad * kRadToDeg}};
}

}  // namespace

nlohmann::json PoseToJson(const Pose2& pose) {
  return {{"x_m", pose.position_m.x()},
          {"y_m", pose.position_m.y()},
          {"yaw_deg", pose.yaw_rad * kRadToDeg}};
}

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
  json["P"] = PoseToJson(plan.right);
  json["Q"] = PoseToJson(plan.left);
  json["checks"] = {{"P", Check(plan.check_right)}, {"Q", Check(plan.check_left)}};
  return json;
}

nlohmann::json GripPlanToJson(const planning::GripPlan& plan,
                              const std::vector<planning::GripFace>& faces) {
  const auto id = [&](int index) { return index >= 0 ? faces[index].id : std::string(); };
  const auto degrees = [](const std::array<double, 4>& q) {
    return nlohmann::json{q[0] * kRadToDeg, q[1] * kRadToDeg, q[2] * kRadToDeg, q[3] * kRadToDeg};
  };
  nlohmann::json candidates = nlohmann::json::array();
  for (const auto& c : plan.candidates) {
    candidates.push_back({{"pair", {id(c.face_left), id(c.face_right)}},
                          {"pose", PoseToJson(c.X_WR)},
                          {"movement_m", c.movement_m},
                          {"feasible", c.feasible},
                          {"rejected_because", c.rejected_because}});
  }
  // Each pair within the span: the angle left inside the friction cones and each hand's
  // push that holds the believed weight (null where the cones leave no line).
  const auto friction_json = [](const planning::FrictionGrip& f) {
    return nlohmann::json{
        {"holds", f.holds},
        {"friction_margin_deg", f.margin_rad * kRadToDeg},
        {"squeeze_needed_n", f.holds ? nlohmann::json(f.squeeze_n) : nlohmann::json(nullptr)}};
  };
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : plan.pairs) {
    nlohmann::json j = friction_json(p.friction);
    j["pair"] = {id(p.face_a), id(p.face_b)};
    pairs.push_back(j);
  }
  nlohmann::json json = {{"status", planning::to_string(plan.status)},
                         {"message", plan.message},
                         {"candidates", candidates},
                         {"pairs", pairs},
                         {"pairs_rejected", plan.pairs_rejected}};
  if (plan.status == planning::GripStatus::kOk) {
    json["pair"] = {id(plan.face_left), id(plan.face_right)};
    json["pose"] = PoseToJson(plan.X_WR);
    json["movement_m"] = plan.movement_m;
    json["turn_deg"] = plan.turn_rad * kRadToDeg;
    json["joints_deg"] = {{"left", degrees(plan.q_left)}, {"right", degrees(plan.q_right)}};
    json["friction"] = friction_json(plan.friction);
    // The squeeze line's distance from the estimated centre of mass (null: none was given).
    json["squeeze_line_offset_mm"] = std::isfinite(plan.squeeze_line_offset_m)
                                         ? nlohmann::json(1e3 * plan.squeeze_line_offset_m)
                                         : nlohmann::json();
  }
  return json;
}

std::vector<DetectedPlaneRecord> ReadPlanesJson(const std::string& path) {
  constexpr double kMaxCoordinateM = 1000.0;
  // detect writes at most 65535 planes (its label image is 16-bit) of a few hundred bytes
  // each: 16 MiB is room enough, and a bound.
  const std::vector<uint8_t> bytes = ReadFileBytes(path, 16u << 20);
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(bytes.begin(), bytes.end());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  if (!json.is_object() || !json.contains("planes") || !json["planes"].is_array()) {
    throw InputError(path + ": expected an object with a 'planes' array (planegrip detect)");
  }
  const auto vec3 = [&](const nlohmann::json& v, const std::string& where) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number()) {
      throw InputError(path + ": " + where + " must be [x, y, z]");
    }
    const Eigen::Vector3d p(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinateM) {
      throw InputError(path + ": " + where + " must be finite and within 1000 m");
    }
    return p;
  };
  if (json["planes"].size() > 65535) {  // detect's label image is 16-bit
    throw InputError(path + ": " + std::to_string(json["planes"].size()) +
                     " planes, at most 65535");
  }
  std::vector<DetectedPlaneRecord> planes;
  for (size_t i = 0; i < json["planes"].size(); ++i) {
    const nlohmann::json& p = json["planes"][i];
    const std::string where = "planes[" + std::to_string(i) + "]";
    for (const char* key : {"normal", "offset_m", "centroid_m", "area_m2", "hull_m"}) {
      if (!p.contains(key)) throw InputError(path + ": " + where + " has no '" + key + "'");
    }
    DetectedPlaneRecord record;
    record.normal = vec3(p["normal"], where + ".normal");
    if (std::abs(record.normal.norm() - 1.0) > 1e-3) {
      throw InputError(path + ": " + where + ".normal must be a unit vector");
    }
    if (!p["offset_m"].is_number() || !p["area_m2"].is_number()) {
      throw InputError(path + ": " + where + ".offset_m and .area_m2 must be numbers");
    }
    record.offset_m = p["offset_m"].get<double>();
    record.area_m2 = p["area_m2"].get<double>();
    if (!(std::abs(record.offset_m) <= kMaxCoordinateM)) {
      throw InputError(path + ": " + where + ".offset_m must be finite and within 1000 m");
    }
    if (!(record.area_m2 >= 0.0 && record.area_m2 <= 1e6)) {
      throw InputError(path + ": " + where + ".area_m2 must be in [0, 1e6] m^2");
    }
    if (p["hull_m"].is_array() && p["hull_m"].size() > 100000) {
      throw InputError(path + ": " + where + ".hull_m has more than 100000 points");
    }
    record.centroid_m = vec3(p["centroid_m"], where + ".centroid_m");
    if (!p["hull_m"].is_array()) throw InputError(path + ": " + where + ".hull_m must be a list");
    for (size_t k = 0; k < p["hull_m"].size(); ++k) {
      record.hull_m.push_back(vec3(p["hull_m"][k], where + ".hull_m[" + std::to_string(k) + "]"));
    }
    planes.push_back(record);
  }
  return planes;
}

}  // namespace planegrip::io
