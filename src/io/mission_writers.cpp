#include "planegrip/io/mission_writers.hpp"

#include <sstream>

#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/plan_writers.hpp"
#include "planegrip/io/plane_writers.hpp"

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

nlohmann::json Posture(const kinematics::ArmPosture& p) {
  return {{"left_rad", p.left}, {"right_rad", p.right}};
}

}  // namespace

namespace {

// A view's registration to the map: what it changed, what fixed it, and how well.
nlohmann::json CorrectionToJson(const mapping::PoseCorrection& c) {
  nlohmann::json j = {{"applied", c.valid},
                      {"matches", c.matches},
                      {"edges", c.edges},
                      {"delta", PoseToJson(c.delta)},
                      {"fixed_directions", c.fixed_directions}};
  if (c.matches > 0) {
    j["std_mm"] = {1e3 * std::sqrt(std::max(c.shift_covariance(0, 0), 0.0)),
                   1e3 * std::sqrt(std::max(c.shift_covariance(1, 1), 0.0))};
    j["turn_std_deg"] = c.turn_std_rad * 180.0 / M_PI;
  }
  if (c.fixed_directions == 1) j["refused_along"] = {c.refused_along.x(), c.refused_along.y()};
  if (!c.refusal.empty()) j["refusal"] = c.refusal;
  nlohmann::json edges = nlohmann::json::array();
  for (const mapping::EdgeMatch& e : c.edge_matches) {
    edges.push_back({{"plane", e.view_plane},
                     {"end", e.high_end ? "high" : "low"},
                     {"residual_mm", 1e3 * e.residual_m},
                     {"used", e.used}});
  }
  if (!edges.empty()) j["edge_matches"] = edges;
  return j;
}

}  // namespace

nlohmann::json MissionReportToJson(const mission::MissionReport& report,
                                   const MissionTruth& truth) {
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
    views.push_back(
        {{"name", v.name},
         {"pose_believed", PoseToJson(v.pose_believed)},
         {"pose_odometry", PoseToJson(v.pose_odometry)},
         {"pose_true", i < truth.view_poses.size() ? PoseToJson(truth.view_poses[i]) : nullptr},
         {"correction", CorrectionToJson(v.correction)},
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
  nlohmann::json motion = nullptr;
  if (report.grip.status == planning::GripStatus::kOk) {
    const auto& m = report.motion;
    motion = {{"status", planning::to_string(m.status)},
              {"message", m.message},
              {"stowed", Posture(m.stowed)},
              {"above", Posture(m.above)},
              {"open", Posture(m.open)},
              {"contact", Posture(m.contact)},
              {"squeeze", Posture(m.squeeze)},
              {"lifted", Posture(m.lifted)},
              {"squeeze_force_n", m.config.squeeze_force_n},
              {"servo_stiffness_nm_per_rad", m.config.servo_stiffness_nm_per_rad},
              {"lift_m", m.lift_m},
              {"carry_m", m.config.carry_m}};
  }
  const auto& man = report.manipulation;
  nlohmann::json manipulation = nullptr;
  if (report.grip.status == planning::GripStatus::kOk &&
      report.motion.status == planning::GripMotionStatus::kOk) {
    manipulation = {{"failure", mission::to_string(man.failure)},
                    {"phase", man.phase},
                    {"message", man.message},
                    {"lifted", man.lifted},
                    {"carried", man.carried},
                    {"arms_stowed", man.arms_stowed},
                    {"contact_travel_m", man.contact_travel_m},
                    {"squeeze_force_n", man.squeeze_force_n},
                    {"lift_load_n", man.lift_load_n},
                    {"measured_mass_kg", man.measured_mass_kg},
                    {"lift_rise_m", man.lift_rise_m},
                    {"lift_judgement", man.lift_judgement},
                    {"commanded_squeeze_n", man.commanded_squeeze_n},
                    {"resqueezes", man.resqueezes},
                    {"duration_s", man.duration_s},
                    {"cycles", man.cycles}};
  }
  nlohmann::json physics = nullptr;
  if (truth.physics != nullptr && !truth.physics->trace.empty()) {
    const sim::PhysicsResult& p = *truth.physics;
    physics = {{"held", sim::to_string(p.held)},
               {"lifted", p.lifted},
               {"carry_started", p.carry_started},
               {"carried", p.carried},
               {"failure", p.failure},
               {"failure_time_s", p.failure_time_s},
               {"clearance_after_lift_m", p.clearance_after_lift_m},
               {"min_clearance_carry_m", p.min_clearance_carry_m},
               {"max_off_hands_m", p.max_off_hands_m},
               {"max_slip_m", p.max_slip_m},
               {"max_tilt_deg", p.max_tilt_rad * 180.0 / M_PI},
               {"carried_m", p.carried_m},
               {"squeeze_force_n", {p.squeeze_force_left_n, p.squeeze_force_right_n}},
               {"sim_time_s", p.sim_time_s}};
  }
  nlohmann::json further = nlohmann::json::array();
  for (const planning::FurtherView& f : report.further_views) {
    nlohmann::json waypoints = nlohmann::json::array();
    for (const Pose2& w : f.waypoints) waypoints.push_back(PoseToJson(w));
    further.push_back(
        f.ok ? nlohmann::json{{"pose", PoseToJson(f.pose)},
                              {"waypoints", waypoints},
                              {"looks_along", {f.looks_along_W.x(), f.looks_along_W.y()}},
                              {"for_face", f.for_face}}
             : nlohmann::json{{"pose", nullptr}, {"message", f.message}});
  }
  const auto polygon = [](const std::vector<Eigen::Vector2d>& points) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& p : points) out.push_back({p.x(), p.y()});
    return out;
  };
  nlohmann::json json = {
      {"success", report.state == mission::MissionState::kCarried},
      {"terminal_state", mission::to_string(report.state)},
      {"message", report.message},
      {"phases", phases},
      {"object_estimate", estimate},
      {"object_truth", {{"width_m", truth.width_m}, {"height_m", truth.height_m}}},
      {"views", views},
      {"observation", ObservationPlanToJson(report.observation)},
      {"grip", GripPlanToJson(report.grip, report.grip_faces)},
      {"motion", motion},
      {"pregrip", report.pregrip.ok
                      ? nlohmann::json{{"pose", PoseToJson(report.pregrip.pose)},
                                       {"back_off_m", report.pregrip.back_off_m}}
                      : nlohmann::json{{"pose", nullptr}, {"message", report.pregrip.message}}},
      {"further_views", further},
      {"footprint",
       {{"seen", polygon(report.footprint.seen_W)},
        {"bound", polygon(report.footprint.bound_W)},
        {"closed", report.footprint.closed},
        {"unseen_area_m2", report.footprint.unseen_area_m2}}},
      {"manipulation", manipulation},
      {"physics", physics},
      {"arms_stowed", report.arms_stowed},
      {"final_pose",
       {{"believed", PoseToJson(report.final_pose_believed)},
        {"true", PoseToJson(truth.final_pose)}}},
      {"compute_ms", report.compute_ms}};
  return json;
}

nlohmann::json MissionReportToJson(const mission::MissionReport& report) {
  nlohmann::json json = MissionReportToJson(report, MissionTruth{});
  json.erase("object_truth");
  return json;
}

void WritePhysicsTraceCsv(const std::string& path, const sim::PhysicsResult& physics) {
  std::ostringstream out;
  out.precision(6);
  out << "t_s,object_x_m,object_y_m,object_z_m,tip_left_x_m,tip_left_y_m,tip_left_z_m,"
         "tip_right_x_m,tip_right_y_m,tip_right_z_m,clearance_m,off_hands_m,force_left_n,"
         "force_right_n\n";
  for (const sim::PhysicsSample& s : physics.trace) {
    out << s.t_s;
    for (const Eigen::Vector3d* v : {&s.object_W, &s.tip_left_W, &s.tip_right_W}) {
      out << ',' << v->x() << ',' << v->y() << ',' << v->z();
    }
    out << ',' << s.clearance_m << ',' << s.off_hands_m << ',' << s.force_left_n << ','
        << s.force_right_n << "\n";
  }
  const std::string text = out.str();
  WriteFileBytes(path, text.data(), text.size());
}

void WriteWorldPlanesPly(const std::string& path,
                         const std::vector<perception::WorldPlane>& planes) {
  size_t vertices = 0, faces = 0;
  for (const auto& p : planes) {
    if (p.hull_W.size() >= 3) vertices += p.hull_W.size(), ++faces;
  }
  std::ostringstream out;
  out.precision(7);
  out << "ply\nformat ascii 1.0\ncomment planegrip fused planes, world frame, metres\n"
      << "element vertex " << vertices << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element face " << faces << "\nproperty list uchar int vertex_indices\nend_header\n";
  int label = 0;
  for (const auto& p : planes) {
    ++label;
    if (p.hull_W.size() < 3) continue;
    uint8_t rgb[3];
    LabelColor(label, rgb);
    for (const Eigen::Vector3d& v : p.hull_W) {
      out << v.x() << ' ' << v.y() << ' ' << v.z() << ' ' << int{rgb[0]} << ' ' << int{rgb[1]}
          << ' ' << int{rgb[2]} << "\n";
    }
  }
  size_t first = 0;
  for (const auto& p : planes) {
    if (p.hull_W.size() < 3) continue;
    out << p.hull_W.size();
    for (size_t k = 0; k < p.hull_W.size(); ++k) out << ' ' << first + k;
    out << "\n";
    first += p.hull_W.size();
  }
  const std::string text = out.str();
  WriteFileBytes(path, text.data(), text.size());
}

}  // namespace planegrip::io
