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

namespace {

// The mission's steps, filling `report` as they go: every failure a named state.
void RunMissionSteps(Robot* robot, const kinematics::RobotModel& model,
                     const sensor::PinholeCamera& camera, double depth_scale_m,
                     const MissionConfig& config, MissionReport& report) {
  // The controller believes of the pads' friction what the grip was planned for.
  GripControllerConfig controller_config = config.controller;
  controller_config.friction_coefficient = config.grip.friction;
  controller_config.friction_safety = config.grip.friction_safety;
  GripController controller(robot, model, controller_config);
  perception::PlaneDetector detector(config.detector);
  mapping::PlaneMap map(config.map);
  sensor::OrganizedCloud cloud;
  // X_WO: the odometry frame in W, the corrections that plane registration has found.
  Pose2 X_WO;
  const auto believed = [&] { return X_WO * robot->Odometry(); };
  const auto move_to = [&](const Pose2& target_W) { robot->MoveTo(X_WO.Inverse() * target_W); };
  // Each phase is recorded, and told to the caller as it ends.
  const auto add_phase = [&](PhaseRecord phase) {
    report.phases.push_back(std::move(phase));
    if (config.on_phase) config.on_phase(report.phases.back());
  };
  // Every failure: a named state, the arms stowed.
  const auto fail = [&](MissionState state, const std::string& message) {
    report.state = state;
    report.message = message;
    report.final_pose_believed = believed();
    report.arms_stowed = controller.Stow();
  };

  // A robot that stopped (an emergency stop, a lost link) is not moved again: the mission
  // ends in its named state with what it has.
  // A camera that gave no frame, or a wrong one: what was wrong, empty while it works.
  std::string camera_fault;
  const auto halted = [&]() -> bool {
    const RobotStop stop = robot->StopReason();
    if (stop == RobotStop::kNone && !camera_fault.empty()) {
      fail(MissionState::kCameraLost, camera_fault);
      return true;
    }
    if (stop == RobotStop::kNone) return false;
    if (stop == RobotStop::kAborted) {
      fail(MissionState::kAborted, "aborted by the operator");
      return true;
    }
    report.state =
        stop == RobotStop::kLinkLost ? MissionState::kLinkLost : MissionState::kRobotStopped;
    report.message = stop == RobotStop::kLinkLost ? "the link to the robot's controller was lost"
                     : stop == RobotStop::kEmergencyStop ? "emergency stop"
                                                         : "the robot's controller stopped itself";
    const std::string why = robot->StopMessage();
    if (!why.empty()) report.message += " (" + why + ")";
    report.final_pose_believed = believed();
    return true;
  };

  // Observe where the robot is, detect, and put the planes in the believed world.
  const auto observe = [&](const std::string& name) {
    ViewRecord view;
    view.name = name;
    view.pose_believed = view.pose_odometry = believed();
    view.depth = robot->Observe();
    if (view.depth.width != camera.width_px || view.depth.height != camera.height_px ||
        view.depth.data.size() != static_cast<size_t>(camera.width_px) * camera.height_px) {
      camera_fault =
          view.depth.data.empty()
              ? "view " + name + ": the camera gave no frame"
              : "view " + name + ": the camera gave a " + std::to_string(view.depth.width) + " x " +
                    std::to_string(view.depth.height) + " frame, not " +
                    std::to_string(camera.width_px) + " x " + std::to_string(camera.height_px);
      return;
    }
    const auto start = Clock::now();
    sensor::BackProject(view.depth, camera, depth_scale_m, &cloud);
    detector.Detect(cloud, &view.detection);
    const Eigen::Isometry3d X_WC = kinematics::CameraPoseInWorld(model, view.pose_believed);
    view.planes = perception::PlanesInWorld(view.detection, X_WC);
    perception::MeasureFaceEnds(view.detection, cloud, X_WC, config.detector,
                                config.face_ends_above_m, &view.planes);
    if (config.correct_poses && !report.views.empty()) {
      // Register to the map: the odometry's slip since the first view, where planes show it.
      view.correction = mapping::RegisterToMap(map, view.planes, view.pose_believed.position_m,
                                               config.registration);
      if (view.correction.valid) {
        view.planes = mapping::Apply(view.correction, view.planes);
        X_WO = view.correction.delta * X_WO;
        view.pose_believed = believed();
      }
    }
    map.Add(view.planes, static_cast<int>(report.views.size()));
    const double ms = Ms(start);
    report.compute_ms += ms;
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
    add_phase({"observe " + name, ms, note});
    report.views.push_back(std::move(view));
  };

  // The first view. When the object's front runs out of the view at a side, its width is
  // unknown (only a lower bound): with `max_back_offs`, back off along the heading and look
  // again, the earlier view discarded.
  observe("O");
  if (halted()) return;
  auto start = Clock::now();
  report.first_estimate = perception::EstimateObject(report.views[0].planes,
                                                     report.views[0].pose_believed, config.object);
  for (int tries = 0; tries < config.max_back_offs &&
                      report.first_estimate.status == perception::ObjectStatus::kOk;
       ++tries) {
    const perception::ImageSides cut =
        perception::PlaneReachesImageSides(report.views[0].detection, report.first_estimate.front);
    if (!cut.any()) break;
    // Far enough back that the front seen so far, stretched by a quarter of its width (at
    // least 50 mm) on each cut side, fits the view with 20 mm to spare.
    const Pose2 here = believed();
    const Eigen::Vector2d heading(std::cos(here.yaw_rad), std::sin(here.yaw_rad));
    const Eigen::Vector2d left_of(-heading.y(), heading.x());
    const Eigen::Vector2d sensor_W =
        kinematics::CameraPoseInWorld(model, here).translation().head<2>();
    const perception::ObjectEstimate& seen = report.first_estimate;
    const double stretch = std::max(0.25 * seen.width_m, 0.05);
    const double lat_l = left_of.dot(seen.l_W - sensor_W) + (cut.left ? stretch : 0.0);
    const double lat_r = left_of.dot(seen.r_W - sensor_W) - (cut.right ? stretch : 0.0);
    const double ahead = 0.5 * heading.dot(seen.l_W + seen.r_W - 2.0 * sensor_W);
    const double half_fov = std::atan(0.5 * camera.width_px / camera.fx_px);
    const double needed = (std::max(std::abs(lat_l), std::abs(lat_r)) + 0.02) / std::tan(half_fov);
    const double back = std::clamp(needed - ahead, 0.05, config.max_back_off_m);
    add_phase({"estimate object", Ms(start),
               "the front runs out of the view: backing off " +
                   std::to_string(static_cast<int>(std::lround(back * 1000))) + " mm"});
    report.views.clear();
    map = mapping::PlaneMap(config.map);
    move_to({here.position_m - back * heading, here.yaw_rad});
    add_phase({"back off", 0.0, ""});
    if (halted()) return;
    observe("O");
    if (halted()) return;
    start = Clock::now();
    report.first_estimate = perception::EstimateObject(
        report.views[0].planes, report.views[0].pose_believed, config.object);
  }
  if (report.first_estimate.status != perception::ObjectStatus::kOk) {
    const std::string message =
        "first view: " + perception::to_string(report.first_estimate.status);
    add_phase({"estimate object", Ms(start), message});
    return fail(MissionState::kNoObjectInView, message);
  }
  const perception::ObjectEstimate& first = report.first_estimate;
  report.observation = planning::PlanObservations(
      {first.l_W, first.r_W, first.top_z_m, first.bottom_z_m}, config.observation);
  double ms = Ms(start);
  report.compute_ms += ms;
  add_phase({"plan views", ms, planning::to_string(report.observation.status)});
  if (report.observation.status != planning::ObservationStatus::kOk &&
      report.observation.status != planning::ObservationStatus::kViewCheckFailed) {
    return fail(MissionState::kViewsNotPlanned, report.observation.message);
  }
  const Pose2 right = report.observation.right, left = report.observation.left;
  for (const auto& [name, pose] :
       config.right_first ? std::vector<std::pair<std::string, Pose2>>{{"P", right}, {"Q", left}}
                          : std::vector<std::pair<std::string, Pose2>>{{"Q", left}, {"P", right}}) {
    move_to(pose);
    add_phase({"move to " + name, 0.0, ""});
    if (halted()) return;
    observe(name);
    if (halted()) return;
  }

  // Fuse and plan the grip; while no pair is grippable, look from a further view at a side a
  // partner would face, and fuse and plan again.
  planning::FurtherViewConfig further = config.further;
  {
    const std::vector<Eigen::Vector2d> body = kinematics::BodyOutline(model, Pose2{});
    further.body_radius_m = 0.0;
    for (const auto& corner : body)
      further.body_radius_m = std::max(further.body_radius_m, corner.norm());
  }
  for (int k = 0;; ++k) {
    start = Clock::now();
    report.fused_planes = map.WorldPlanes();
    report.fused_estimate = perception::EstimateObject(
        report.fused_planes, report.views[0].pose_believed, config.object);
    std::vector<Eigen::Vector2d> sensors_W;
    for (const ViewRecord& view : report.views) {
      sensors_W.push_back(
          kinematics::CameraPoseInWorld(model, view.pose_believed).translation().head<2>());
    }
    report.footprint = perception::BoundFootprint(report.fused_planes, report.fused_estimate,
                                                  sensors_W, config.footprint);
    ms = Ms(start);
    report.compute_ms += ms;
    add_phase({"fuse views", ms, std::to_string(report.fused_planes.size()) + " planes"});

    start = Clock::now();
    report.grip_faces.clear();
    for (int i : report.fused_estimate.faces) {
      const perception::WorldPlane& p = report.fused_planes[i];
      report.grip_faces.push_back(
          {std::to_string(i), p.plane.normal, p.centroid_W, p.hull_W, p.area_m2});
    }
    planning::GripPlannerConfig grip_config = config.grip;
    for (const ViewRecord& view : report.views) {
      grip_config.seen_from_W.push_back(view.pose_believed.position_m);
    }
    // The squeeze line through the estimated centre of mass: the seen footprint's centroid
    // (the bound's, which reaches into what no view saw, lies far behind it).
    if (config.grip_through_centre && report.fused_estimate.footprint_W.size() >= 3) {
      grip_config.mass_centre_W = PolygonCentroid(report.fused_estimate.footprint_W);
    }
    report.grip = planning::PlanGrip(report.grip_faces, report.footprint.bound_W, believed(), model,
                                     grip_config);
    ms = Ms(start);
    report.compute_ms += ms;
    add_phase({"plan grip", ms, planning::to_string(report.grip.status)});
    // A pair the arms cannot reach is no reason to stop looking: a side not yet seen may
    // hold the partner of a face that gives a reachable pair (a box turned 40 deg: the pair
    // the further view found squeezes along its long faces, out of reach).
    if (report.grip.status == planning::GripStatus::kOk || k >= further.max_views) break;
    start = Clock::now();
    std::vector<planning::FaceOutline> outlines;
    for (const planning::GripFace& face : report.grip_faces) {
      outlines.push_back({face.normal_W, face.hull_W, face.area_m2});
    }
    planning::ObservationPlannerConfig sensor = config.observation;
    sensor.half_horizontal_fov_rad = std::atan(0.5 * camera.width_px / camera.fx_px);
    report.further_views.push_back(planning::PlanFurtherView(
        outlines, report.footprint.bound_W, report.fused_estimate.top_z_m,
        report.fused_estimate.bottom_z_m, sensors_W, believed(),
        std::atan(config.grip.friction / config.grip.friction_safety), sensor, further));
    const planning::FurtherView& plan = report.further_views.back();
    ms = Ms(start);
    report.compute_ms += ms;
    const std::string name = "F" + std::to_string(k + 1);
    add_phase({"plan further view", ms,
               plan.ok ? name + " in " + std::to_string(plan.waypoints.size()) + " moves"
                       : plan.message});
    if (!plan.ok) break;
    for (const Pose2& waypoint : plan.waypoints) {
      move_to(waypoint);
      if (halted()) return;
    }
    add_phase({"move to " + name, 0.0, ""});
    observe(name);
    if (halted()) return;
  }
  if (report.grip.status != planning::GripStatus::kOk) {
    return fail(report.grip.status == planning::GripStatus::kNoFeasiblePose
                    ? MissionState::kGripUnreachable
                    : MissionState::kNoGrippablePair,
                report.grip.message);
  }
  start = Clock::now();
  report.motion = planning::PlanGripMotion(report.grip, report.fused_estimate.top_z_m, model,
                                           config.grip, config.motion);
  ms = Ms(start);
  report.compute_ms += ms;
  add_phase({"plan arm motion", ms, planning::to_string(report.motion.status)});
  if (report.motion.status != planning::GripMotionStatus::kOk) {
    return fail(MissionState::kGripUnreachable, report.motion.message);
  }
  // The staged approach: from the pre-grip pose G the camera sees the face towards R whole;
  // registering that view to the map corrects the pose odometry believes, and the last move
  // is planned from the corrected pose. While a correction is larger than the bound, go to G
  // again and look again (the pose it was taken from is now known better).
  if (config.pregrip.max_views > 0 && config.correct_poses) {
    start = Clock::now();
    // Each object face by its measured ends (its outline reaches past them along the floor
    // crease, which would put G farther back than it needs to be), its top and bottom.
    std::vector<planning::FaceOutline> outlines;
    for (int i : report.fused_estimate.faces) {
      const perception::WorldPlane& p = report.fused_planes[i];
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
    planning::ObservationPlannerConfig sensor = config.observation;
    sensor.half_horizontal_fov_rad = std::atan(0.5 * camera.width_px / camera.fx_px);
    report.pregrip = planning::PlanPreGripView(report.grip.X_WR, outlines, sensor, config.pregrip);
    ms = Ms(start);
    report.compute_ms += ms;
    add_phase({"plan pre-grip view", ms,
               report.pregrip.ok ? std::to_string(static_cast<int>(
                                       std::lround(1e3 * report.pregrip.back_off_m))) +
                                       " mm behind R"
                                 : report.pregrip.message});
    for (int k = 1; report.pregrip.ok && k <= config.pregrip.max_views; ++k) {
      const std::string name = "G" + std::to_string(k);
      move_to(report.pregrip.pose);
      add_phase({"move to " + name, 0.0, ""});
      if (halted()) return;
      observe(name);
      if (halted()) return;
      // The correction's size at the robot: how far the believed pose moved.
      const ViewRecord& seen = report.views.back();
      if (!seen.correction.valid) break;
      if ((seen.pose_believed.position_m - seen.pose_odometry.position_m).norm() <=
              config.pregrip.repeat_above_m &&
          std::abs(WrapAngle(seen.pose_believed.yaw_rad - seen.pose_odometry.yaw_rad)) <=
              config.pregrip.repeat_above_rad) {
        break;
      }
    }
  }
  move_to(report.grip.X_WR);
  add_phase({"move to R", 0.0, ""});
  if (halted()) return;
  report.final_pose_believed = report.grip_pose_believed = believed();
  report.manipulation = controller.Run(report.motion);
  report.arms_stowed = controller.ArmsStowed();
  const GripOutcome& grip = report.manipulation;
  add_phase({"grip, lift, carry", 0.0, grip.carried ? "carried" : grip.message});
  if (!grip.carried) {
    const std::string message = grip.phase + ": " + grip.message;
    switch (grip.failure) {
      case GripFailure::kNoFace:
      case GripFailure::kCloseLimit:
        return fail(MissionState::kNoContact, message);
      case GripFailure::kLiftUnreachable:
        return fail(MissionState::kGripUnreachable, message);
      case GripFailure::kNotLifted:
        return fail(MissionState::kNotLifted, message);
      case GripFailure::kTooHeavy:
        return fail(MissionState::kTooHeavy, message);
      case GripFailure::kStopped:
        if (!halted()) report.state = MissionState::kRobotStopped, report.message = message;
        return;
      default:
        return fail(MissionState::kObjectSlipped, message);
    }
  }
  report.state = MissionState::kCarried;
  report.message =
      "gripped, lifted and carried " +
      std::to_string(static_cast<int>(std::lround(report.motion.config.carry_m * 100))) + " cm";
  return;
}

}  // namespace

MissionReport RunMission(Robot* robot, const kinematics::RobotModel& model,
                         const sensor::PinholeCamera& camera, double depth_scale_m,
                         const MissionConfig& config) {
  MissionReport report;
  try {
    RunMissionSteps(robot, model, camera, depth_scale_m, config, report);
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
