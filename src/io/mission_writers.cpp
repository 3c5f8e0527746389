#include "planegrip/io/mission_writers.hpp"

#include "planegrip/io/plan_writers.hpp"

namespace planegrip::io {
namespace {

nlohmann::json Estimate(const perception::ObjectEstimate& e) {
  return {{"status", perception::to_string(e.status)},
          {"width_m", e.width_m},
          {"height_m", e.height_m},
          {"l_m", {e.l_W.x(), e.l_W.y()}},
          {"r_m", {e.r_W.x(), e.r_W.y()}},
          {"faces", e.faces.size()}};
}

}  // namespace

nlohmann::json MissionReportToJson(const mission::MissionReport& report, const MissionTruth& truth) {
  nlohmann::json phases = nlohmann::json::array();
  for (const auto& p : report.phases) {
    phases.push_back({{"name", p.name}, {"compute_ms", p.compute_ms}, {"note", p.note}});
  }
  nlohmann::json views = nlohmann::json::array();
  for (size_t i = 0; i < report.views.size(); ++i) {
    const auto& v = report.views[i];
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& p : v.planes) {
      planes.push_back({{"normal", {p.plane.normal.x(), p.plane.normal.y(), p.plane.normal.z()}},
                        {"centroid_m", {p.centroid_W.x(), p.centroid_W.y(), p.centroid_W.z()}},
                        {"area_m2", p.area_m2},
                        {"pixels", p.pixels}});
    }
    views.push_back({{"name", v.name},
                     {"pose_believed", PoseToJson(v.pose_believed)},
                     {"pose_true", i < truth.view_poses.size() ? PoseToJson(truth.view_poses[i]) : nullptr},
                     {"correction", {{"applied", v.correction.valid},
                                     {"matches", v.correction.matches},
                                     {"delta", PoseToJson(v.correction.delta)}}},
                     {"planes", planes}});
  }
  // Width and height as the paper measures them: from the first view (Section 6.2); the
  // fused map's estimate beside it, and the distance between the faces chosen to grip.
  nlohmann::json estimate = Estimate(report.first_estimate);
  estimate["fused"] = Estimate(report.fused_estimate);
  if (report.grip.status == planning::GripStatus::kOk) {
    const auto& a = report.grip_faces[report.grip.face_left];
    const auto& b = report.grip_faces[report.grip.face_right];
    estimate["grip_faces_apart_m"] = std::abs(a.normal_W.normalized().dot(b.centre_W - a.centre_W));
  }
  nlohmann::json json = {
      // Gripping is decided by physics, which the simulator does not have yet: no run succeeds.
      {"success", false},
      {"terminal_state", mission::to_string(report.state)},
      {"message", report.message},
      {"phases", phases},
      {"object_estimate", estimate},
      {"object_truth", {{"width_m", truth.width_m}, {"height_m", truth.height_m}}},
      {"views", views},
      {"observation", ObservationPlanToJson(report.observation)},
      {"grip", GripPlanToJson(report.grip, report.grip_faces)},
      {"final_pose", {{"believed", PoseToJson(report.final_pose_believed)}, {"true", PoseToJson(truth.final_pose)}}},
      {"compute_ms", report.compute_ms}};
  return json;
}

}  // namespace planegrip::io
