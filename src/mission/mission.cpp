#include "planegrip/mission/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"

namespace planegrip::mission {
namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

}  // namespace

std::string to_string(MissionState state) {
  switch (state) {
    case MissionState::kNoObjectInView:
      return "no_object_in_view";
    case MissionState::kViewsNotPlanned:
      return "views_not_planned";
    case MissionState::kNoGrippablePair:
      return "no_grippable_pair";
    case MissionState::kGripUnreachable:
      return "grip_unreachable";
    case MissionState::kNoContact:
      return "no_contact";
    case MissionState::kObjectSlipped:
      return "object_slipped";
    case MissionState::kNotLifted:
      return "not_lifted";
    case MissionState::kTooHeavy:
      return "too_heavy";
    case MissionState::kRobotStopped:
      return "robot_stopped";
    case MissionState::kLinkLost:
      return "link_lost";
    case MissionState::kAborted:
      return "aborted";
    case MissionState::kCameraLost:
      return "camera_lost";
    case MissionState::kError:
      return "error";
    case MissionState::kCarried:
      return "carried";
  }
  return "unknown";
}

bool MissionStateFromString(const std::string& name, MissionState* state) {
  for (int i = 0; i <= static_cast<int>(MissionState::kCarried); ++i) {
    if (to_string(static_cast<MissionState>(i)) == name) {
      *state = static_cast<MissionState>(i);
      return true;
    }
  }
  return false;
}

namespace {}  // namespace

std::vector<planning::GripFace> GripFacesOf(const std::vector<perception::WorldPlane>& planes,
                                            const std::vector<int>& faces) {
  std::vector<planning::GripFace> out;
  for (int i : faces) {
    const perception::WorldPlane& p = planes.at(i);
    out.push_back({std::to_string(i), p.plane.normal, p.centroid_W, p.hull_W, p.area_m2});
  }
  return out;
}

std::vector<planning::FaceOutline> FaceOutlinesByTheirEnds(
    const std::vector<perception::WorldPlane>& planes, const std::vector<int>& faces) {
  std::vector<planning::FaceOutline> outlines;
  for (int i : faces) {
    const perception::WorldPlane& p = planes.at(i);
    planning::FaceOutline face{p.plane.normal, p.hull_W, p.area_m2};
    if (p.has_ends) {
      double top = -INFINITY, bottom = INFINITY;
      for (const auto& h : p.hull_W) top = std::max(top, h.z()), bottom = std::min(bottom, h.z());
      face.hull_W.clear();
      for (const Eigen::Vector3d* end : {&p.end_lo_W, &p.end_hi_W}) {
        for (double z : {bottom, top}) face.hull_W.emplace_back(end->x(), end->y(), z);
      }
    }
    outlines.push_back(std::move(face));
  }
  return outlines;
}

namespace {

// The mission as a pipeline: its state as members, one method per phase, each returning
// whether the mission goes on (false: it ended, its named state set, the arms stowed where
// the robot still answers).
class MissionRun {
 public:
  MissionRun(Robot* robot, const kinematics::RobotModel& model, const sensor::PinholeCamera& camera,
             double depth_scale_m, const MissionConfig& config, MissionReport& report)
      : robot_(robot),
        model_(model),
        camera_(camera),
        depth_scale_m_(depth_scale_m),
        config_(config),
        report_(report),
        controller_(robot, model, ControllerConfig(config)),
        detector_(config.detector),
        map_(config.map) {}

  void Run() {
    if (!FirstLook()) return;
    if (!PlannedViews()) return;
    if (!FuseAndPlan()) return;
    if (!PlanArms()) return;
    if (!Approach()) return;
    Manipulate();
  }

 private:
  // The controller believes of the pads' friction what the grip was planned for.
  static GripControllerConfig ControllerConfig(const MissionConfig& config) {
    GripControllerConfig c = config.controller;
    c.friction_coefficient = config.grip.friction;
    c.friction_safety = config.grip.friction_safety;
    return c;
  }

  // The camera's field of view for the view planners.
  planning::ObservationPlannerConfig SensorConfig() const {
    planning::ObservationPlannerConfig sensor = config_.observation;
    sensor.half_horizontal_fov_rad = sensor::HalfHorizontalFov(camera_);
    return sensor;
  }

  Pose2 Believed() const { return X_WO_ * robot_->Odometry(); }
  void MoveTo(const Pose2& target_W) { robot_->MoveTo(X_WO_.Inverse() * target_W); }

  // Each phase is recorded, and told to the caller as it ends.
  void AddPhase(PhaseRecord phase) {
    report_.phases.push_back(std::move(phase));
    if (config_.on_phase) config_.on_phase(report_.phases.back());
  }
  // Times a computation and adds it to the mission's.
  double Computed(Clock::time_point since) {
    const double ms = Ms(since);
    report_.compute_ms += ms;
    return ms;
  }

  // Every failure: a named state, the arms stowed. False, for `return Fail(...)`.
  bool Fail(MissionState state, const std::string& message) {
    report_.state = state;
    report_.message = message;
    report_.final_pose_believed = Believed();
    report_.arms_stowed = controller_.Stow();
    return false;
  }

  // A robot that stopped (an emergency stop, a lost link) is not moved again: the mission
  // ends in its named state with what it has. So does a camera that gave no frame, or a
  // wrong one.
  bool Halted() {
    const RobotStop stop = robot_->StopReason();
    if (stop == RobotStop::kNone && !camera_fault_.empty()) {
      Fail(MissionState::kCameraLost, camera_fault_);
      return true;
    }
    if (stop == RobotStop::kNone) return false;
    if (stop == RobotStop::kAborted) {
      Fail(MissionState::kAborted, "aborted by the operator");
      return true;
    }
    report_.state =
        stop == RobotStop::kLinkLost ? MissionState::kLinkLost : MissionState::kRobotStopped;
    report_.message = stop == RobotStop::kLinkLost ? "the link to the robot's controller was lost"
                      : stop == RobotStop::kEmergencyStop ? "emergency stop"
                                                          : "the robot's controller stopped itself";
    const std::string why = robot_->StopMessage();
    if (!why.empty()) report_.message += " (" + why + ")";
    report_.final_pose_believed = Believed();
    return true;
  }

  // Moves, then observes, each step checked for a stop: false when the mission ended.
  bool MoveAndObserve(const std::vector<Pose2>& waypoints, const std::string& name) {
    for (const Pose2& waypoint : waypoints) {
      MoveTo(waypoint);
      if (Halted()) return false;
    }
    AddPhase({"move to " + name, 0.0, ""});
    Observe(name);
    return !Halted();
  }

  // Observe where the robot is, detect, put the planes in the believed world, register them
  // to the map (all views but the first) and add them to it.
  void Observe(const std::string& name) {
    ViewRecord view;
    view.name = name;
    view.pose_believed = view.pose_odometry = Believed();
    view.depth = robot_->Observe();
    if (view.depth.width != camera_.width_px || view.depth.height != camera_.height_px ||
        view.depth.data.size() != static_cast<size_t>(camera_.width_px) * camera_.height_px) {
      camera_fault_ =
          view.depth.data.empty()
              ? "view " + name + ": the camera gave no frame"
              : "view " + name + ": the camera gave a " + std::to_string(view.depth.width) + " x " +
                    std::to_string(view.depth.height) + " frame, not " +
                    std::to_string(camera_.width_px) + " x " + std::to_string(camera_.height_px);
      return;
    }
    const auto start = Clock::now();
    sensor::BackProject(view.depth, camera_, depth_scale_m_, &cloud_);
    detector_.Detect(cloud_, &view.detection);
    const Eigen::Isometry3d X_WC = kinematics::CameraPoseInWorld(model_, view.pose_believed);
    view.planes = perception::PlanesInWorld(view.detection, X_WC);
    perception::MeasureFaceEnds(view.detection, cloud_, X_WC, config_.detector,
                                config_.face_ends_above_m, &view.planes);
    if (config_.correct_poses && !report_.views.empty()) {
      // Register to the map: the odometry's slip since the first view, where planes show it.
      view.correction = mapping::RegisterToMap(map_, view.planes, view.pose_believed.position_m,
                                               config_.registration);
      if (view.correction.valid) {
        view.planes = mapping::Apply(view.correction, view.planes);
        X_WO_ = view.correction.delta * X_WO_;
        view.pose_believed = Believed();
      }
    }
    map_.Add(view.planes, static_cast<int>(report_.views.size()));
    const double ms = Computed(start);
    std::string note = std::to_string(view.detection.planes.size()) + " planes";
    if (view.correction.valid) {
      const Eigen::Vector2d moved = view.pose_believed.position_m - view.pose_odometry.position_m;
      char text[96];
      std::snprintf(
          text, sizeof text, "; corrected by (%.1f, %.1f) mm, %.2f deg", 1e3 * moved.x(),
          1e3 * moved.y(),
          WrapAngle(view.pose_believed.yaw_rad - view.pose_odometry.yaw_rad) * 180 / M_PI);
      note += text;
    } else if (!view.correction.refusal.empty()) {
      note += "; not corrected: " + view.correction.refusal;
    }
    AddPhase({"observe " + name, ms, note});
    report_.views.push_back(std::move(view));
  }

  // The first view, and the object estimated from it. When the object's front runs out of
  // the view at a side, its width is unknown (only a lower bound): with `max_back_offs`,
  // back off along the heading and look again, the earlier view discarded.
  bool FirstLook() {
    Observe("O");
    if (Halted()) return false;
    auto start = Clock::now();
    report_.first_estimate = perception::EstimateObject(
        report_.views[0].planes, report_.views[0].pose_believed, config_.object);
    for (int tries = 0; tries < config_.max_back_offs &&
                        report_.first_estimate.status == perception::ObjectStatus::kOk;
         ++tries) {
      const perception::ImageSides cut = perception::PlaneReachesImageSides(
          report_.views[0].detection, report_.first_estimate.front);
      if (!cut.any()) break;
      const Pose2 here = Believed();
      const perception::ObjectEstimate& seen = report_.first_estimate;
      const double back = planning::BackOffForCutFront(
          seen.l_W, seen.r_W, seen.width_m, cut.left, cut.right, here,
          kinematics::CameraPoseInWorld(model_, here).translation().head<2>(),
          sensor::HalfHorizontalFov(camera_), config_.max_back_off_m);
      AddPhase({"estimate object", Ms(start),
                "the front runs out of the view: backing off " +
                    std::to_string(static_cast<int>(std::lround(back * 1000))) + " mm"});
      report_.views.clear();
      map_ = mapping::PlaneMap(config_.map);
      MoveTo({here.position_m - back * here.Heading(), here.yaw_rad});
      AddPhase({"back off", 0.0, ""});
      if (Halted()) return false;
      Observe("O");
      if (Halted()) return false;
      start = Clock::now();
      report_.first_estimate = perception::EstimateObject(
          report_.views[0].planes, report_.views[0].pose_believed, config_.object);
    }
    if (report_.first_estimate.status != perception::ObjectStatus::kOk) {
      const std::string message =
          "first view: " + perception::to_string(report_.first_estimate.status);
      AddPhase({"estimate object", Ms(start), message});
      return Fail(MissionState::kNoObjectInView, message);
    }
    first_look_start_ = start;
    return true;
  }

  // P and Q planned from the first estimate (Eqs. 2-4), then visited in the configured order.
  bool PlannedViews() {
    const perception::ObjectEstimate& first = report_.first_estimate;
    report_.observation = planning::PlanObservations(
        {first.l_W, first.r_W, first.top_z_m, first.bottom_z_m}, config_.observation);
    AddPhase({"plan views", Computed(first_look_start_),
              planning::to_string(report_.observation.status)});
    if (report_.observation.status != planning::ObservationStatus::kOk &&
        report_.observation.status != planning::ObservationStatus::kViewCheckFailed) {
      return Fail(MissionState::kViewsNotPlanned, report_.observation.message);
    }
    const Pose2 right = report_.observation.right, left = report_.observation.left;
    for (const auto& [name, pose] :
         config_.right_first
             ? std::vector<std::pair<std::string, Pose2>>{{"P", right}, {"Q", left}}
             : std::vector<std::pair<std::string, Pose2>>{{"Q", left}, {"P", right}}) {
      if (!MoveAndObserve({pose}, name)) return false;
    }
    return true;
  }

  // The map's planes fused, the object estimated from them and the footprint bounded; then
  // the grip planned on the object's faces.
  void FuseViews() {
    auto start = Clock::now();
    report_.fused_planes = map_.WorldPlanes();
    report_.fused_estimate = perception::EstimateObject(
        report_.fused_planes, report_.views[0].pose_believed, config_.object);
    sensors_W_.clear();
    for (const ViewRecord& view : report_.views) {
      sensors_W_.push_back(
          kinematics::CameraPoseInWorld(model_, view.pose_believed).translation().head<2>());
    }
    report_.footprint = perception::BoundFootprint(report_.fused_planes, report_.fused_estimate,
                                                   sensors_W_, config_.footprint);
    AddPhase(
        {"fuse views", Computed(start), std::to_string(report_.fused_planes.size()) + " planes"});
  }

  void PlanGrip() {
    auto start = Clock::now();
    report_.grip_faces = GripFacesOf(report_.fused_planes, report_.fused_estimate.faces);
    planning::GripPlannerConfig grip_config = config_.grip;
    for (const ViewRecord& view : report_.views) {
      grip_config.seen_from_W.push_back(view.pose_believed.position_m);
    }
    // The squeeze line through the estimated centre of mass: the seen footprint's centroid
    // (the bound's, which reaches into what no view saw, lies far behind it).
    if (config_.grip_through_centre && report_.fused_estimate.footprint_W.size() >= 3) {
      grip_config.mass_centre_W = PolygonCentroid(report_.fused_estimate.footprint_W);
    }
    report_.grip = planning::PlanGrip(report_.grip_faces, report_.footprint.bound_W, Believed(),
                                      model_, grip_config);
    AddPhase({"plan grip", Computed(start), planning::to_string(report_.grip.status)});
  }

  // Fuse and plan the grip; while no pair is grippable, look from a further view at a side
  // a grip would need, and fuse and plan again. A pair the arms cannot reach is no reason to
  // stop looking: a side not yet seen may hold the partner of a face that gives a reachable
  // pair (a box turned 40 deg: the pair the first further view finds squeezes along its
  // long faces, out of reach).
  bool FuseAndPlan() {
    planning::FurtherViewConfig further = config_.further;
    further.body_radius_m = 0.0;
    for (const auto& corner : kinematics::BodyOutline(model_, Pose2{})) {
      further.body_radius_m = std::max(further.body_radius_m, corner.norm());
    }
    for (int k = 0;; ++k) {
      FuseViews();
      PlanGrip();
      if (report_.grip.status == planning::GripStatus::kOk || k >= further.max_views) break;
      const auto start = Clock::now();
      std::vector<planning::FaceOutline> outlines;
      for (const planning::GripFace& face : report_.grip_faces) {
        outlines.push_back({face.normal_W, face.hull_W, face.area_m2});
      }
      report_.further_views.push_back(planning::PlanFurtherView(
          outlines, report_.footprint.bound_W, report_.fused_estimate.top_z_m,
          report_.fused_estimate.bottom_z_m, sensors_W_, Believed(),
          std::atan(config_.grip.friction / config_.grip.friction_safety), SensorConfig(),
          further));
      const planning::FurtherView& plan = report_.further_views.back();
      const std::string name = "F" + std::to_string(k + 1);
      AddPhase({"plan further view", Computed(start),
                plan.ok ? name + " in " + std::to_string(plan.waypoints.size()) + " moves"
                        : plan.message});
      if (!plan.ok) break;
      if (!MoveAndObserve(plan.waypoints, name)) return false;
    }
    if (report_.grip.status != planning::GripStatus::kOk) {
      return Fail(report_.grip.status == planning::GripStatus::kNoFeasiblePose
                      ? MissionState::kGripUnreachable
                      : MissionState::kNoGrippablePair,
                  report_.grip.message);
    }
    return true;
  }

  bool PlanArms() {
    const auto start = Clock::now();
    report_.motion = planning::PlanGripMotion(report_.grip, report_.fused_estimate.top_z_m, model_,
                                              config_.grip, config_.motion);
    AddPhase({"plan arm motion", Computed(start), planning::to_string(report_.motion.status)});
    if (report_.motion.status != planning::GripMotionStatus::kOk) {
      return Fail(MissionState::kGripUnreachable, report_.motion.message);
    }
    return true;
  }

  // The staged approach: from the pre-grip pose G the camera sees the face towards R whole;
  // registering that view to the map corrects the pose odometry believes, and the last move
  // is planned from the corrected pose. While a correction is larger than the bound, go to G
  // again and look again (the pose it was taken from is now known better). Then R.
  bool Approach() {
    if (config_.pregrip.max_views > 0 && config_.correct_poses) {
      const auto start = Clock::now();
      report_.pregrip = planning::PlanPreGripView(
          report_.grip.X_WR,
          FaceOutlinesByTheirEnds(report_.fused_planes, report_.fused_estimate.faces),
          SensorConfig(), config_.pregrip);
      AddPhase({"plan pre-grip view", Computed(start),
                report_.pregrip.ok ? std::to_string(static_cast<int>(
                                         std::lround(1e3 * report_.pregrip.back_off_m))) +
                                         " mm behind R"
                                   : report_.pregrip.message});
      for (int k = 1; report_.pregrip.ok && k <= config_.pregrip.max_views; ++k) {
        if (!MoveAndObserve({report_.pregrip.pose}, "G" + std::to_string(k))) return false;
        // The correction's size at the robot: how far the believed pose moved.
        const ViewRecord& seen = report_.views.back();
        if (!seen.correction.valid) break;
        if ((seen.pose_believed.position_m - seen.pose_odometry.position_m).norm() <=
                config_.pregrip.repeat_above_m &&
            std::abs(WrapAngle(seen.pose_believed.yaw_rad - seen.pose_odometry.yaw_rad)) <=
                config_.pregrip.repeat_above_rad) {
          break;
        }
      }
    }
    MoveTo(report_.grip.X_WR);
    AddPhase({"move to R", 0.0, ""});
    if (Halted()) return false;
    report_.final_pose_believed = report_.grip_pose_believed = Believed();
    return true;
  }

  // Grip, lift and carry; the controller's failure named as the mission's state.
  void Manipulate() {
    report_.manipulation = controller_.Run(report_.motion);
    report_.arms_stowed = controller_.ArmsStowed();
    const GripOutcome& grip = report_.manipulation;
    AddPhase({"grip, lift, carry", 0.0, grip.carried ? "carried" : grip.message});
    if (!grip.carried) {
      const std::string message = grip.phase + ": " + grip.message;
      switch (grip.failure) {
        case GripFailure::kNoFace:
        case GripFailure::kCloseLimit:
          Fail(MissionState::kNoContact, message);
          return;
        case GripFailure::kLiftUnreachable:
          Fail(MissionState::kGripUnreachable, message);
          return;
        case GripFailure::kNotLifted:
          Fail(MissionState::kNotLifted, message);
          return;
        case GripFailure::kTooHeavy:
          Fail(MissionState::kTooHeavy, message);
          return;
        case GripFailure::kStopped:
          if (!Halted()) report_.state = MissionState::kRobotStopped, report_.message = message;
          return;
        default:
          Fail(MissionState::kObjectSlipped, message);
          return;
      }
    }
    report_.state = MissionState::kCarried;
    report_.message =
        "gripped, lifted and carried " +
        std::to_string(static_cast<int>(std::lround(report_.motion.config.carry_m * 100))) + " cm";
  }

  Robot* robot_;
  const kinematics::RobotModel& model_;
  const sensor::PinholeCamera& camera_;
  double depth_scale_m_;
  const MissionConfig& config_;
  MissionReport& report_;
  GripController controller_;
  perception::PlaneDetector detector_;
  mapping::PlaneMap map_;
  sensor::OrganizedCloud cloud_;
  Pose2 X_WO_;                // the odometry frame in W: the corrections registration found
  std::string camera_fault_;  // what was wrong with the camera's last frame, empty while it works
  std::vector<Eigen::Vector2d> sensors_W_;  // where each view's camera stood (W)
  Clock::time_point first_look_start_;      // the first estimate's start, for "plan views"
};

}  // namespace

MissionReport RunMission(Robot* robot, const kinematics::RobotModel& model,
                         const sensor::PinholeCamera& camera, double depth_scale_m,
                         const MissionConfig& config) {
  MissionReport report;
  try {
    MissionRun(robot, model, camera, depth_scale_m, config, report).Run();
  } catch (const InputError&) {
    throw;  // bad settings, found before the robot moves: the caller's error to report
  } catch (const std::exception& e) {
    // Anything else that fails half-way still ends in a named state, with the arms stowed if
    // the robot still answers.
    report.state = MissionState::kError;
    report.message = std::string("the mission failed: ") + e.what();
    try {
      report.arms_stowed = GripController(robot, model, config.controller).Stow();
    } catch (const std::exception&) {
      report.arms_stowed = false;
    }
  }
  return report;
}

}  // namespace planegrip::mission
