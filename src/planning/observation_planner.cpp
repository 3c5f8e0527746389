#include "planegrip/planning/observation_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"

namespace planegrip::planning {

std::string to_string(ObservationStatus status) {
  switch (status) {
    case ObservationStatus::kInvalidExtent:
      return "invalid_extent";
    case ObservationStatus::kTopNeverInView:
      return "top_never_in_view";
    case ObservationStatus::kViewCheckFailed:
      return "view_check_failed";
    case ObservationStatus::kOk:
      return "ok";
  }
  return "unknown";
}

void ValidateConfig(const ObservationPlannerConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("observation planner: " + field + " must be " + range);
  };
  if (!(c.sensor_height_m > 0.0)) fail("sensor height", "positive");
  if (!std::isfinite(c.sensor_forward_m)) fail("sensor forward offset", "finite");
  if (!(c.sensor_pitch_rad > -M_PI / 2 && c.sensor_pitch_rad < M_PI / 2)) {
    fail("sensor pitch", "in (-90, 90) deg");
  }
  if (!(c.vertical_fov_rad > 0.0 && c.vertical_fov_rad < M_PI)) {
    fail("vertical field of view", "in (0, 180) deg");
  }
  if (!(c.half_horizontal_fov_rad > 0.0 && c.half_horizontal_fov_rad < M_PI / 2)) {
    fail("half horizontal field of view", "in (0, 90) deg");
  }
  if (!(c.margin_m >= 0.0)) fail("margin", ">= 0");
  if (!(c.phi_rad > M_PI / 2 && c.phi_rad < M_PI)) fail("phi", "in (90, 180) deg");
}

ViewCheck CheckView(const ObjectExtent& extent, const Pose2& X_WB,
                    const ObservationPlannerConfig& config) {
  ViewCheck check;
  const Eigen::Vector2d heading = X_WB.Heading();
  const Eigen::Vector2d left(-heading.y(), heading.x());
  const Eigen::Vector2d sensor = X_WB.position_m + config.sensor_forward_m * heading;
  const double cos_pitch = std::cos(config.sensor_pitch_rad);
  const double sin_pitch = std::sin(config.sensor_pitch_rad);
  bool in_front = true;
  for (const Eigen::Vector2d& end : {extent.l_W, extent.r_W}) {
    for (double z : {extent.bottom_z_m, extent.top_z_m}) {
      const Eigen::Vector2d d = end - sensor;
      const double ahead = d.dot(heading), side = d.dot(left), up = z - config.sensor_height_m;
      // The optical axis: ahead, pitched down by theta_s.
      const double along = ahead * cos_pitch - up * sin_pitch;
      const double above = ahead * sin_pitch + up * cos_pitch;
      in_front = in_front && along > 0.0;
      check.max_horizontal_angle_rad =
          std::max(check.max_horizontal_angle_rad, std::abs(std::atan2(side, along)));
      check.max_vertical_angle_rad =
          std::max(check.max_vertical_angle_rad, std::abs(std::atan2(above, along)));
    }
  }
  constexpr double kSlack = 1e-9;
  check.front_in_horizontal_fov =
      in_front && check.max_horizontal_angle_rad <= config.half_horizontal_fov_rad + kSlack;
  check.height_in_vertical_fov =
      in_front && check.max_vertical_angle_rad <= 0.5 * config.vertical_fov_rad + kSlack;
  return check;
}

ObservationPlan PlanObservations(const ObjectExtent& extent,
                                 const ObservationPlannerConfig& config) {
  ValidateConfig(config);
  ObservationPlan plan;
  plan.height_m = extent.top_z_m - extent.bottom_z_m;  // Eq. (1)
  plan.width_m = (extent.l_W - extent.r_W).norm();     // Eq. (2), in any orientation
  if (!(plan.height_m > 0.0) || !(plan.width_m > 0.0)) {
    plan.message = "the object has no width or no height";
    return plan;
  }
  const double theta_s = config.sensor_pitch_rad, theta_v = config.vertical_fov_rad;
  const double theta_h = config.half_horizontal_fov_rad, phi = config.phi_rad;
  const double above_bottom = config.sensor_height_m - extent.bottom_z_m;
  const double above_top = config.sensor_height_m - extent.top_z_m;

  // Eq. (3): the lowest ray of the view reaches the floor at the object's foot.
  const double lowest = M_PI / 2 - theta_s - theta_v / 2;
  plan.d_b_m = (lowest > 0.0 ? above_bottom * std::tan(lowest) : 0.0) + config.margin_m;
  // Eq. (4): the highest ray of the view at the object's top.
  const double upward = theta_v / 2 - theta_s;  // elevation of the highest ray
  if (above_top > 0.0 && upward > 0.0) {
    plan.d_t_m = std::numeric_limits<double>::infinity();
  } else if (above_top > 0.0) {
    plan.d_t_m = above_top * std::tan(M_PI / 2 - theta_s + theta_v / 2);
  } else if (upward > 0.0) {
    plan.d_t_m = -above_top / std::tan(upward);  // a nearest distance, not a farthest
    plan.d_t_is_lower_bound = true;
  } else {
    plan.status = ObservationStatus::kTopNeverInView;
    plan.message = "the object is taller than the sensor and the sensor's view points down";
    return plan;
  }
  // Eq. (5): the axis at one end point, the other end point at the edge of the view.
  plan.d_h_m = plan.width_m * std::sin(theta_h + phi) / std::sin(theta_h);

  // D: more than D_b and D_h, less than D_t; else the paper's compromise.
  plan.d_m = std::max(plan.d_b_m, plan.d_h_m);
  if (plan.d_t_is_lower_bound) {
    plan.d_m = std::max(plan.d_m, plan.d_t_m);
  } else if (!(plan.d_m < plan.d_t_m)) {
    plan.d_m = 0.5 * (plan.d_b_m + plan.d_h_m);
    plan.fallback = true;
  }

  // Eqs. (6)-(9).
  const Eigen::Vector2d a_r = (extent.l_W - extent.r_W) / plan.width_m;
  const Eigen::Vector2d p_r = Rotation2(phi - M_PI) * a_r;
  const Eigen::Vector2d p_l = -(Rotation2(M_PI - phi) * a_r);
  plan.sensor_right_W = extent.r_W - plan.d_m * p_r;
  plan.sensor_left_W = extent.l_W - plan.d_m * p_l;
  // The sensor sits sensor_forward_m ahead of the robot centre, along the heading.
  plan.right = {plan.sensor_right_W - config.sensor_forward_m * p_r, std::atan2(p_r.y(), p_r.x())};
  plan.left = {plan.sensor_left_W - config.sensor_forward_m * p_l, std::atan2(p_l.y(), p_l.x())};

  plan.check_right = CheckView(extent, plan.right, config);
  plan.check_left = CheckView(extent, plan.left, config);
  if (plan.check_right.ok() && plan.check_left.ok()) {
    plan.status = ObservationStatus::kOk;
    return plan;
  }
  plan.status = ObservationStatus::kViewCheckFailed;
  for (const auto& [name, check] : {std::make_pair("P (right)", plan.check_right),
                                    std::make_pair("Q (left)", plan.check_left)}) {
    if (!check.front_in_horizontal_fov) {
      plan.message += std::string(plan.message.empty() ? "" : "; ") + "at " + name +
                      " the front face is not inside the horizontal field of view";
    }
    if (!check.height_in_vertical_fov) {
      plan.message += std::string(plan.message.empty() ? "" : "; ") + "at " + name +
                      " the object's full height is not inside the vertical field of view";
    }
  }
  return plan;
}

void ValidateConfig(const PreGripConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("pre-grip view: " + field + " must be " + range);
  };
  if (c.max_views < 0 || c.max_views > 10) fail("max_views", "in [0, 10]");
  if (!(c.repeat_above_m >= 0.0 && std::isfinite(c.repeat_above_m))) fail("repeat_above_m", ">= 0");
  if (!(c.repeat_above_rad >= 0.0 && std::isfinite(c.repeat_above_rad))) {
    fail("repeat_above_deg", ">= 0");
  }
  if (!(c.fov_margin_rad >= 0.0 && c.fov_margin_rad < 0.5)) fail("fov_margin_deg", "in [0, 28)");
  if (!(c.min_range_m >= 0.0 && c.min_range_m < 2.0)) fail("min_range_m", "in [0, 2)");
  if (!(c.max_back_off_m > 0.0 && c.max_back_off_m <= 5.0)) fail("max_back_off_m", "in (0, 5]");
}

PreGripView PlanPreGripView(const Pose2& X_WR, const std::vector<FaceOutline>& faces,
                            const ObservationPlannerConfig& sensor, const PreGripConfig& config) {
  ValidateConfig(config);
  PreGripView view;
  const Eigen::Vector2d heading = X_WR.Heading();
  // The largest face turned towards R (its normal within 60 deg of R's backward direction).
  double best_area = 0.0;
  for (size_t i = 0; i < faces.size(); ++i) {
    const Eigen::Vector2d n = faces[i].normal_W.head<2>();
    if (faces[i].hull_W.size() < 3 || n.norm() < 0.5 || -n.normalized().dot(heading) < 0.5)
      continue;
    if (faces[i].area_m2 > best_area) best_area = faces[i].area_m2, view.face = static_cast<int>(i);
  }
  if (view.face < 0) {
    view.message = "no face of the object faces the grip pose's heading";
    return view;
  }
  // The face as the view check takes it: its two ends along the face, its top and bottom.
  const FaceOutline& face = faces[view.face];
  const Eigen::Vector2d n = face.normal_W.head<2>().normalized();
  const Eigen::Vector2d along(-n.y(), n.x());
  ObjectExtent extent;
  double lo = INFINITY, hi = -INFINITY;
  extent.top_z_m = -INFINITY, extent.bottom_z_m = INFINITY;
  for (const auto& h : face.hull_W) {
    const double s = along.dot(h.head<2>());
    if (s < lo) lo = s, extent.l_W = h.head<2>();
    if (s > hi) hi = s, extent.r_W = h.head<2>();
    extent.top_z_m = std::max(extent.top_z_m, h.z());
    extent.bottom_z_m = std::min(extent.bottom_z_m, h.z());
  }
  // Project both ends onto the face's line, so that the check sees the face's front edge.
  const Eigen::Vector2d centre = 0.5 * (extent.l_W + extent.r_W);
  extent.l_W = centre + (lo - along.dot(centre)) * along;
  extent.r_W = centre + (hi - along.dot(centre)) * along;
  ObservationPlannerConfig narrowed = sensor;
  narrowed.half_horizontal_fov_rad = sensor.half_horizontal_fov_rad - config.fov_margin_rad;
  constexpr double kStep = 0.005;
  for (double back = 0.0; back <= config.max_back_off_m + 1e-9; back += kStep) {
    const Pose2 G{X_WR.position_m - back * heading, X_WR.yaw_rad};
    const Eigen::Vector2d sensor_W = G.position_m + sensor.sensor_forward_m * heading;
    const double range =
        std::min(heading.dot(extent.l_W - sensor_W), heading.dot(extent.r_W - sensor_W));
    if (range < config.min_range_m) continue;
    view.check = CheckView(extent, G, narrowed);
    if (!view.check.ok()) continue;
    view.ok = true;
    view.pose = G;
    view.back_off_m = back;
    return view;
  }
  view.message = "no pose within " + std::to_string(config.max_back_off_m) +
                 " m behind the grip pose sees its front face whole";
  return view;
}

double BackOffForCutFront(const Eigen::Vector2d& l_W, const Eigen::Vector2d& r_W, double width_m,
                          bool cut_left, bool cut_right, const Pose2& robot_W,
                          const Eigen::Vector2d& sensor_W, double half_horizontal_fov_rad,
                          double max_back_off_m) {
  const Eigen::Vector2d heading = robot_W.Heading();
  const Eigen::Vector2d left_of(-heading.y(), heading.x());
  const double stretch = std::max(0.25 * width_m, 0.05);
  const double lat_l = left_of.dot(l_W - sensor_W) + (cut_left ? stretch : 0.0);
  const double lat_r = left_of.dot(r_W - sensor_W) - (cut_right ? stretch : 0.0);
  const double ahead = 0.5 * heading.dot(l_W + r_W - 2.0 * sensor_W);
  const double needed =
      (std::max(std::abs(lat_l), std::abs(lat_r)) + 0.02) / std::tan(half_horizontal_fov_rad);
  return std::clamp(needed - ahead, 0.05, max_back_off_m);
}

void ValidateConfig(const FurtherViewConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("further views: " + field + " must be " + range);
  };
  if (c.max_views < 0 || c.max_views > 10) fail("max_views", "in [0, 10]");
  if (!(c.looked_within_rad >= 0.0 && c.looked_within_rad <= M_PI)) {
    fail("looked_within_deg", "in [0, 180]");
  }
  if (!(c.body_radius_m > 0.0 && c.body_radius_m < 5.0)) fail("body_radius_m", "in (0, 5)");
  if (!(c.clearance_m >= 0.0 && c.clearance_m < 2.0)) fail("clearance_m", "in [0, 2)");
  if (!(c.fov_margin_rad >= 0.0 && c.fov_margin_rad < 0.5)) fail("fov_margin_deg", "in [0, 28)");
  if (!(c.max_range_m > 0.0 && c.max_range_m <= 10.0)) fail("max_range_m", "in (0, 10]");
  if (!(c.max_step_rad > 0.01 && c.max_step_rad <= M_PI / 2)) fail("max_step_deg", "in (0.6, 90]");
  if (!(c.max_turn_to_known_rad >= 0.0 && c.max_turn_to_known_rad <= M_PI / 3)) {
    fail("max_turn_to_known_deg", "in [0, 60]");
  }
  if (!(c.known_within_rad > 0.0 && c.known_within_rad < M_PI / 2)) {
    fail("known_within_deg", "in (0, 90)");
  }
  if (!(c.known_min_area_m2 >= 0.0 && c.known_min_area_m2 < 1.0))
    fail("known_min_area_m2", "in [0, 1)");
}

namespace {

double AngleBetween(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
}

// Whether the body's circle, its centre moved from a to b, keeps `clear` off the polygon.
bool PathClear(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& a,
               const Eigen::Vector2d& b, double clear) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.01)));
  for (int k = 0; k <= steps; ++k) {
    if (DistanceToPolygon(polygon, a + (b - a) * (static_cast<double>(k) / steps)) < clear) {
      return false;
    }
  }
  return true;
}

}  // namespace

FurtherView PlanFurtherView(const std::vector<FaceOutline>& faces,
                            const std::vector<Eigen::Vector2d>& bound_W, double top_z_m,
                            double bottom_z_m, const std::vector<Eigen::Vector2d>& seen_from_W,
                            const Pose2& robot_W, double partner_within_rad,
                            const ObservationPlannerConfig& sensor,
                            const FurtherViewConfig& config) {
  ValidateConfig(config);
  FurtherView view;
  if (bound_W.size() < 3) {
    view.message = "no footprint to look around";
    return view;
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : bound_W) centre += p;
  centre /= static_cast<double>(bound_W.size());
  // The sides a partner would face that nothing has shown yet.
  struct Side {
    Eigen::Vector2d u;
    int face;
    double turn;  // around the object from the robot
  };
  std::vector<Side> sides;
  const Eigen::Vector2d robot_dir = robot_W.position_m - centre;
  for (size_t i = 0; i < faces.size(); ++i) {
    const Eigen::Vector2d n = faces[i].normal_W.head<2>();
    if (n.norm() < 0.9) continue;  // not upright
    const Eigen::Vector2d u = -n.normalized();
    bool partnered = false, looked = false;
    for (const auto& f : faces) {
      const Eigen::Vector2d m = f.normal_W.head<2>();
      if (m.norm() >= 0.9 && AngleBetween(m, u) <= partner_within_rad) partnered = true;
    }
    for (const auto& s : seen_from_W) {
      if (AngleBetween(s - centre, u) <= config.looked_within_rad) looked = true;
    }
    if (!partnered && !looked) {
      sides.push_back({u, static_cast<int>(i), AngleBetween(robot_dir, u)});
    }
  }
  if (sides.empty()) {
    view.message = "every face's partner side was seen or looked at";
    return view;
  }
  std::sort(sides.begin(), sides.end(),
            [](const Side& a, const Side& b) { return a.turn < b.turn; });
  ObservationPlannerConfig narrowed = sensor;
  narrowed.half_horizontal_fov_rad = sensor.half_horizontal_fov_rad - config.fov_margin_rad;
  const double clear = config.body_radius_m + config.clearance_m;
  for (const Side& side : sides) {
    // Look from where a face the map has is in view too (turned from square on towards the
    // robot first, in 5 deg steps), so that registration has a face to match: square on, a
    // missing side's neighbours are edge-on. Then the nearest pose on that line through the
    // centre that sees the bound whole.
    Eigen::Vector2d u = side.u;
    const double towards_robot =
        side.u.x() * robot_dir.y() - side.u.y() * robot_dir.x() >= 0.0 ? 1.0 : -1.0;
    bool sees_known = false;
    for (double turn = 0.0; turn <= config.max_turn_to_known_rad + 1e-9 && !sees_known;
         turn += 5.0 * M_PI / 180.0) {
      for (const double sign : {towards_robot, -towards_robot}) {
        const Eigen::Vector2d v = Rotation2(sign * turn) * side.u;
        for (const auto& f : faces) {
          const Eigen::Vector2d m = f.normal_W.head<2>();
          if (m.norm() >= 0.9 && f.area_m2 >= config.known_min_area_m2 &&
              AngleBetween(m, v) <= config.known_within_rad) {
            sees_known = true;
          }
        }
        if (sees_known) {
          u = v;
          break;
        }
      }
    }
    bool found = false;
    for (double d = 0.1; d <= config.max_range_m + 1e-9 && !found; d += 0.01) {
      const Pose2 pose{centre + d * u, std::atan2(-u.y(), -u.x())};
      if (DistanceToPolygon(bound_W, pose.position_m) < clear) continue;
      // Every corner of the bound, top and bottom, inside the view (the most oblique need not
      // be the extreme across the line of sight: a nearer one can be).
      bool seen_whole = true;
      for (const auto& p : bound_W) {
        seen_whole = seen_whole && CheckView({p, p, top_z_m, bottom_z_m}, pose, narrowed).ok();
      }
      if (!seen_whole) continue;
      view.pose = pose;
      found = true;
    }
    if (!found) continue;
    // Round the object, the shorter way, on a circle through the farther of the robot and
    // the pose, widened until every move keeps the body clear.
    const double a0 = std::atan2(robot_dir.y(), robot_dir.x());
    const double a1 = std::atan2(u.y(), u.x());
    const double sweep = WrapAngle(a1 - a0);
    const int moves =
        std::max(1, static_cast<int>(std::ceil(std::abs(sweep) / config.max_step_rad)));
    const double d1 = (view.pose.position_m - centre).norm();
    for (double radius = std::max(robot_dir.norm(), d1); radius <= config.max_range_m + 1e-9;
         radius += 0.05) {
      std::vector<Eigen::Vector2d> points;
      if (std::abs(robot_dir.norm() - radius) > 1e-3)
        points.push_back(centre + radius * robot_dir.normalized());
      for (int k = 1; k <= moves; ++k) {
        const double a = a0 + sweep * k / moves;
        points.push_back(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
      }
      if (std::abs(d1 - radius) > 1e-3) points.push_back(view.pose.position_m);
      // The first move may start nearer than `clear` (the bound is wider than the object):
      // it must not come nearer still.
      bool clear_all = true;
      Eigen::Vector2d from = robot_W.position_m;
      double keep = std::min(clear, DistanceToPolygon(bound_W, from) - 0.005);
      for (const auto& p : points) {
        if (!PathClear(bound_W, from, p, keep)) clear_all = false;
        from = p;
        keep = clear;
      }
      if (!clear_all) continue;
      // Each stop faces along its next move (the base turns on the spot towards a target).
      view.waypoints.clear();
      for (size_t k = 0; k + 1 < points.size(); ++k) {
        const Eigen::Vector2d next = points[k + 1] - points[k];
        view.waypoints.push_back({points[k], std::atan2(next.y(), next.x())});
      }
      view.waypoints.push_back(view.pose);
      view.ok = true;
      view.looks_along_W = side.u;
      view.for_face = side.face;
      return view;
    }
  }
  view.message = "no pose within " + std::to_string(config.max_range_m) +
                 " m of the object sees a side not yet seen whole, with the body clear of it";
  return view;
}

}  // namespace planegrip::planning
