#include "planegrip/planning/grip_planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include "planegrip/core/error.hpp"
#include "planegrip/kinematics/leg_ik.hpp"

namespace planegrip::planning {
namespace {

// Whether two convex polygons (counter-clockwise or not) overlap, by separating axes.
bool ConvexOverlap(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                   double clearance) {
  if (a.size() < 3 || b.size() < 3) return false;
  for (const auto* polygon : {&a, &b}) {
    for (size_t i = 0, n = polygon->size(); i < n; ++i) {
      const Eigen::Vector2d edge = (*polygon)[(i + 1) % n] - (*polygon)[i];
      const Eigen::Vector2d axis = Eigen::Vector2d(-edge.y(), edge.x()).normalized();
      double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
      double b_min = a_min, b_max = -a_min;
      for (const auto& p : a)
        a_min = std::min(a_min, p.dot(axis)), a_max = std::max(a_max, p.dot(axis));
      for (const auto& p : b)
        b_min = std::min(b_min, p.dot(axis)), b_max = std::max(b_max, p.dot(axis));
      if (a_max + clearance <= b_min || b_max + clearance <= a_min) return false;
    }
  }
  return true;
}

// Half the width of a hand's pad: the extent across the hand (its y axis) of the collision
// boxes of the wrist yaw's link, the hand; 0 without a box.
double PadHalfWidth(const kinematics::LegModel& leg) {
  double half = 0.0;
  for (const kinematics::ChainJoint& joint : leg.chain) {
    if (joint.actuated != 3) continue;
    for (const kinematics::LinkBox& box : joint.child_boxes) {
      const double across = box.origin.linear().row(1).cwiseAbs().dot(0.5 * box.size_m);
      half = std::max(half, std::abs(box.origin.translation().y()) + across);
    }
  }
  return half;
}

// The heights at which a pad `half_width` wide, flat on the face over its centre on the floor,
// lies on what was seen of it (a lower bound of the face): its centre `margin` inside the
// outline and both its side edges inside. A rigid pad on a face whose normal is known to a
// degree touches on whichever edge the error picks, so all of its width must be on the face.
// Each side of the convex outline bounds the height of each of the three points from below
// or above (the distance inside is affine in the height): an interval within [0, top_z].
struct Heights {
  double lo = 1.0, hi = 0.0;  // empty when lo > hi
  bool empty() const { return lo > hi; }
};
Heights PadHeights(const GripFace& face, double half_width, double margin, double top_z) {
  Heights h{0.0, top_z};
  const size_t k = face.hull_W.size();
  if (k < 3) return h;  // no outline to keep the pad on: any height
  const Eigen::Vector3d n = face.normal_W.normalized();
  const Eigen::Vector3d along = Eigen::Vector3d(-n.y(), n.x(), 0.0).normalized();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : face.hull_W) centre += p;
  centre /= static_cast<double>(k);
  // The pad's centre and side edges on the floor, each with how far inside it must stay.
  const Eigen::Vector3d foot(face.centre_W.x(), face.centre_W.y(), 0.0);
  const std::array<std::pair<Eigen::Vector3d, double>, 3> points = {
      std::pair{foot, margin}, std::pair{foot + half_width * along, 0.0},
      std::pair{foot - half_width * along, 0.0}};
  for (size_t i = 0; i < k; ++i) {
    const Eigen::Vector3d a = face.hull_W[i], b = face.hull_W[(i + 1) % k];
    Eigen::Vector3d inward = n.cross(b - a).normalized();
    if (inward.dot(centre - a) < 0.0) inward = -inward;
    for (const auto& [p0, need] : points) {
      // inside = inward . (p0 - a) + inward.z z, at least `need`.
      const double at_floor = inward.dot(p0 - a), slope = inward.z();
      if (std::abs(slope) < 1e-12) {
        if (at_floor < need) return {};
      } else if (slope > 0.0) {
        h.lo = std::max(h.lo, (need - at_floor) / slope);
      } else {
        h.hi = std::min(h.hi, (need - at_floor) / slope);
      }
    }
  }
  return h;
}

// Distance from p to a convex polygon (0 inside).
// A convex polygon with what its distance queries need, computed once: its orientation and
// a circle around it.
struct ConvexRegion {
  explicit ConvexRegion(const std::vector<Eigen::Vector2d>& polygon) : points(polygon) {
    double area = 0.0;
    for (size_t i = 0, n = points.size(); i < n; ++i) {
      const Eigen::Vector2d& a = points[i];
      const Eigen::Vector2d& b = points[(i + 1) % n];
      area += a.x() * b.y() - b.x() * a.y();
      centre += a;
    }
    orientation = area >= 0.0 ? 1.0 : -1.0;
    if (!points.empty()) centre /= static_cast<double>(points.size());
    for (const auto& p : points) radius = std::max(radius, (p - centre).norm());
  }

  // Distance from p (0 inside); infinite for fewer than 3 points.
  double Distance(const Eigen::Vector2d& p) const {
    if (points.size() < 3) return std::numeric_limits<double>::infinity();
    bool inside = true;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = 0, n = points.size(); i < n; ++i) {
      const Eigen::Vector2d& a = points[i];
      const Eigen::Vector2d& b = points[(i + 1) % n];
      const Eigen::Vector2d e = b - a;
      if (orientation * (e.x() * (p - a).y() - e.y() * (p - a).x()) < 0.0) inside = false;
      const double t = std::clamp((p - a).dot(e) / std::max(e.squaredNorm(), 1e-18), 0.0, 1.0);
      nearest = std::min(nearest, (p - (a + t * e)).norm());
    }
    return inside ? 0.0 : nearest;
  }

  const std::vector<Eigen::Vector2d>& points;
  double orientation = 1.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

struct PairGeometry {
  int left = -1, right = -1;  // face indices as the robot at R sees them
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  Eigen::Vector2d f = Eigen::Vector2d::Zero();  // unit direction of the line f
  double cost_m = 0.0;                          // the grip's cost added to the movement (score)
  double z = 0.0;                               // both hands' height: the squeeze line is level
  bool parallel = true;                         // else each pad is turned flat on its face
  // Where each hand takes its face on the floor (left: faces[left]'s), and the squeeze line's
  // distance from the estimated centre of mass (NaN: none given).
  Eigen::Vector2d at_left = Eigen::Vector2d::Zero(), at_right = Eigen::Vector2d::Zero();
  double offset_m = std::numeric_limits<double>::quiet_NaN();
};

// Where a pair's two pads go on the floor (at_a on the first face), the heights at which each
// lies on its face, and the squeeze line's distance from the estimated centre of mass.
struct Placement {
  Eigen::Vector2d at_a, at_b;
  Heights ha, hb;
  double offset_m;
};

// The object's top, for the arms' clearance and the grip's height: the highest point of the
// faces' outlines.
double TopOf(const std::vector<GripFace>& faces) {
  double top_z = 0.0;
  for (const GripFace& f : faces) {
    top_z = std::max(top_z, f.centre_W.z());
    for (const auto& h : f.hull_W) top_z = std::max(top_z, h.z());
  }
  return top_z;
}

}  // namespace

std::string to_string(GripStatus status) {
  switch (status) {
    case GripStatus::kNoParallelPair:
      return "no_parallel_pair";
    case GripStatus::kTooWide:
      return "too_wide";
    case GripStatus::kHandOffFace:
      return "hand_off_face";
    case GripStatus::kOutsideFrictionCones:
      return "outside_friction_cones";
    case GripStatus::kNoFeasiblePose:
      return "no_feasible_pose";
    case GripStatus::kOk:
      return "ok";
  }
  return "unknown";
}

void ValidateConfig(const GripPlannerConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("grip planner: " + field + " must be " + range);
  };
  if (!(c.parallel_tolerance_rad > 0.0 && c.parallel_tolerance_rad < M_PI / 4)) {
    fail("parallel_tolerance_deg", "in (0, 45)");
  }
  if (!(c.horizontal_tolerance_rad >= 0.0 && c.horizontal_tolerance_rad < M_PI / 2)) {
    fail("horizontal_tolerance_deg", "in [0, 90)");
  }
  if (!(c.min_area_m2 >= 0.0)) fail("min_area_m2", ">= 0");
  if (!(c.max_span_m > 0.0)) fail("max_span_m", "> 0");
  if (!(c.min_separation_m >= 0.0 && c.min_separation_m < c.max_span_m)) {
    fail("min_separation_m", "in [0, max_span_m)");
  }
  if (!(c.across_tolerance_rad > 0.0 && c.across_tolerance_rad < M_PI / 2)) {
    fail("across_tolerance_deg", "in (0, 90)");
  }
  if (!(c.sample_step_m > 0.0)) fail("sample_step_m", "> 0");
  if (!(c.max_distance_m > c.sample_step_m)) fail("max_distance_m", "> sample_step_m");
  if (!(c.hand_margin_m >= 0.0)) fail("hand_margin_m", ">= 0");
  if (!(c.body_clearance_m >= 0.0)) fail("body_clearance_m", ">= 0");
  if (!(c.tie_tolerance_m >= 0.0)) fail("tie_tolerance_m", ">= 0");
  if (!(c.margin_weight_m_per_rad >= 0.0 && c.margin_weight_m_per_rad <= 100.0)) {
    fail("margin_weight_m_per_rad", "in [0, 100]");
  }
  if (!(c.squeeze_weight_m_per_n >= 0.0 && c.squeeze_weight_m_per_n <= 10.0)) {
    fail("squeeze_weight_m_per_n", "in [0, 10]");
  }
  if (!(c.approach_clearance_m >= 0.0 && c.approach_clearance_m <= 0.2)) {
    fail("approach_clearance_m", "in [0, 0.2]");
  }
  if (!(c.lift_m >= 0.0 && c.lift_m <= 0.3)) fail("lift_m", "in [0, 0.3]");
  if (!(c.reach_past_m >= 0.0 && c.reach_past_m <= 0.2)) fail("reach_past_m", "in [0, 0.2]");
  if (!(c.arm_clearance_m >= 0.0 && c.arm_clearance_m <= 0.2))
    fail("arm_clearance_m", "in [0, 0.2]");
  if (!(c.friction >= 0.01 && c.friction <= 5.0)) fail("friction", "in [0.01, 5]");
  if (!(c.friction_safety >= 1.0 && c.friction_safety <= 10.0)) {
    fail("friction_safety", "in [1, 10]");
  }
  if (!(c.believed_mass_kg > 0.0 && c.believed_mass_kg <= 100.0)) {
    fail("believed_mass_kg", "in (0, 100]");
  }
}

FrictionGrip FrictionGripOf(const Eigen::Vector3d& normal_a, const Eigen::Vector3d& normal_b,
                            const GripPlannerConfig& config) {
  constexpr double kGravity = 9.81;
  FrictionGrip grip;
  const Eigen::Vector3d na = normal_a.normalized(), nb = normal_b.normalized();
  Eigen::Vector2d line = nb.head<2>() - na.head<2>();
  if (line.norm() < 1e-9) {  // the two face the same way: no line squeezes between them
    grip.deviation_rad = M_PI / 2;
  } else {
    grip.line = line.normalized();
    const Eigen::Vector3d d(grip.line.x(), grip.line.y(), 0.0);
    grip.deviation_rad = std::max(std::acos(std::clamp(d.dot(-na), -1.0, 1.0)),
                                  std::acos(std::clamp(d.dot(nb), -1.0, 1.0)));
  }
  const double mu = config.friction / config.friction_safety;
  grip.margin_rad = std::atan(mu) - grip.deviation_rad;
  const double tan_beta = std::tan(std::min(grip.deviation_rad, M_PI / 2 - 1e-9));
  grip.holds = grip.margin_rad > 0.0;
  grip.squeeze_n = grip.holds ? 0.5 * config.believed_mass_kg * kGravity /
                                    std::sqrt(mu * mu - tan_beta * tan_beta)
                              : std::numeric_limits<double>::infinity();
  return grip;
}

bool ArmHitsObject(const kinematics::LegModel& leg, const std::array<double, 4>& q,
                   const Pose2& X_WB, const std::vector<Eigen::Vector2d>& footprint_W,
                   double top_z_m, double clearance_m) {
  if (footprint_W.size() < 3) return false;
  const ConvexRegion region(footprint_W);
  const std::vector<Eigen::Vector3d> points = kinematics::LegPoints(leg, q);
  const Eigen::Isometry3d X = ToIsometry3(X_WB);
  // The links from the hip to the wrist: every segment but the hand's, sampled every 5 mm.
  for (size_t i = 0; i + 2 < points.size(); ++i) {
    const Eigen::Vector3d a = X * points[i], b = X * points[i + 1];
    // A link whose floor projection stays clearance_m outside the circle around the
    // footprint cannot come near the object: no need to sample it.
    const Eigen::Vector2d a2 = a.head<2>(), ab2 = b.head<2>() - a2;
    const double t =
        std::clamp((region.centre - a2).dot(ab2) / std::max(ab2.squaredNorm(), 1e-18), 0.0, 1.0);
    if ((a2 + t * ab2 - region.centre).norm() - region.radius >= clearance_m) continue;
    const int samples = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
    for (int k = 0; k <= samples; ++k) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / samples);
      const double below_top = top_z_m - p.z();  // > 0: at the object's height
      if (below_top <= -clearance_m) continue;   // high enough above the top
      const double d = region.Distance(p.head<2>());
      const double distance = below_top >= 0.0 ? d : std::hypot(d, below_top);
      if (distance < clearance_m) return true;
    }
  }
  return false;
}

namespace {

// One call of PlanGrip, stage by stage: the faces a hand can take, the pairs and where their
// pads go, every pose on each pair's line f (both arms' IK and clearances), the best of them,
// and the edge of its feasible stretch. The members are the call's inputs and its plan.
class GripSearch {
 public:
  GripSearch(const std::vector<GripFace>& faces, const std::vector<Eigen::Vector2d>& footprint_W,
             const Pose2& X_WB, const kinematics::RobotModel& robot,
             const GripPlannerConfig& config, GripPlan& plan)
      : faces(faces),
        footprint_W(footprint_W),
        X_WB(X_WB),
        robot(robot),
        config(config),
        plan(plan),
        left_leg(robot.legs[robot.left_hand]),
        right_leg(robot.legs[robot.right_hand]),
        top_z(TopOf(faces)) {}

  // Grippable faces: not horizontal, not small (each other one named in pairs_rejected).
  std::vector<int> UsableFaces() {
    std::vector<int> usable;
    for (size_t i = 0; i < faces.size(); ++i) {
      const double tilt = std::acos(std::min(1.0, std::abs(faces[i].normal_W.normalized().z())));
      if (tilt < M_PI / 2 - config.horizontal_tolerance_rad) {
        plan.pairs_rejected.push_back("face " + faces[i].id + " is horizontal");
      } else if (faces[i].area_m2 < config.min_area_m2) {
        plan.pairs_rejected.push_back("face " + faces[i].id + " is too small to grip");
      } else {
        usable.push_back(static_cast<int>(i));
      }
    }
    return usable;
  }

  // The pairs (parallel, or inside the friction cones) within the span, both pads on their
  // faces, one per placement of its pads; none: the plan's status and message say why.
  std::vector<PairGeometry> Pairs(const std::vector<int>& usable) {
    // Where each face takes a pad: the heights at which all of its width lies on the face.
    const double pad_half_width = std::max(PadHalfWidth(left_leg), PadHalfWidth(right_leg));
    std::vector<Heights> pad_heights(faces.size());
    for (const int i : usable)
      pad_heights[i] = PadHeights(faces[i], pad_half_width, config.hand_margin_m, top_z);
    // Pairs (parallel, or inside the friction cones) within the span, both pads on their faces.
    std::vector<PairGeometry> pairs;
    bool any_parallel = false, any_in_span = false, any_outside_cones = false;
    const double cos_parallel = std::cos(config.parallel_tolerance_rad);
    for (size_t a = 0; a < usable.size(); ++a) {
      for (size_t b = a + 1; b < usable.size(); ++b) {
        const GripFace& fa = faces[usable[a]];
        const GripFace& fb = faces[usable[b]];
        const std::string name = "(" + fa.id + ", " + fb.id + ")";
        // Parallel faces (the paper's case), or two that lean on a squeeze line inside both
        // friction cones (a wedge's): the line is then the one the pair squeezes along.
        const bool parallel =
            std::abs(fa.normal_W.normalized().dot(fb.normal_W.normalized())) >= cos_parallel;
        const FrictionGrip cones = FrictionGripOf(fa.normal_W, fb.normal_W, config);
        if (!parallel && !cones.holds) {
          // Faces that oppose each other (normals over 120 deg apart) but lean too far for the
          // friction: a pair the cones refuse. Others (a front and its side) are no pair at all.
          if (fa.normal_W.normalized().dot(fb.normal_W.normalized()) < -0.5) {
            plan.pairs.push_back({usable[a], usable[b], cones});
            plan.pairs_rejected.push_back(name +
                                          ": the line between them leaves the friction cones");
            any_outside_cones = true;
          }
          continue;
        }
        // Parallel is not enough: the two must face away from each other across the object,
        // with the line between their centres along the normals (where the hands press).
        const Eigen::Vector3d n = parallel ? fa.normal_W.normalized()
                                           : Eigen::Vector3d(-cones.line.x(), -cones.line.y(), 0.0);
        const Eigen::Vector2d A = fa.centre_W.head<2>(), B = fb.centre_W.head<2>();
        const double span = std::abs(n.dot(fb.centre_W - fa.centre_W));  // the grip's width
        if (span < config.min_separation_m) {
          plan.pairs_rejected.push_back(name + " lie in one plane: nothing to squeeze");
          continue;
        }
        const Eigen::Vector2d n_xy = n.head<2>().normalized();
        if ((B - A).norm() < 1e-9 ||
            std::abs((B - A).normalized().dot(n_xy)) < std::cos(config.across_tolerance_rad)) {
          plan.pairs_rejected.push_back(name + ": the line between them does not cross them");
          continue;
        }
        any_parallel = true;
        if (span > config.max_span_m) {
          plan.pairs_rejected.push_back(name + " is " + std::to_string(span) +
                                        " m apart, wider than the hands' span");
          continue;
        }
        any_in_span = true;
        const std::vector<Placement> placements = PlacementsOf(
            fa, fb, n_xy, pad_heights[usable[a]], pad_heights[usable[b]], pad_half_width);
        const Placement& first = placements.front();
        if (first.ha.empty() || first.hb.empty()) {
          plan.pairs_rejected.push_back(name + ": a hand's pad would not land inside its face");
          continue;
        }
        // Both hands at one height, the nearest to half the object's top (its centre of mass for
        // an upright prism) where both pads lie on their faces: a squeeze line that climbs from
        // one hand to the other passes farther from the centre of mass, whose moment about it
        // the pads' twisting friction must hold (a heptagon gripped 40 mm higher on one face than
        // the other turned in the hands as they rose).
        if (std::max(first.ha.lo, first.hb.lo) > std::min(first.ha.hi, first.hb.hi)) {
          plan.pairs_rejected.push_back(name +
                                        ": no height at which both pads land inside their faces");
          continue;
        }
        const FrictionGrip& friction = cones;
        plan.pairs.push_back({usable[a], usable[b], friction});
        if (!friction.holds) {
          plan.pairs_rejected.push_back(name + ": the line between them leaves the friction cones");
          any_outside_cones = true;
          continue;
        }
        AddPoses(usable[a], usable[b], placements, (B - A).normalized(), parallel, friction,
                 &pairs);
      }
    }
    if (pairs.empty()) SayWhyNoPair(any_parallel, any_in_span, any_outside_cones);
    return pairs;
  }

  // Every pose of every pair in score order (or all of them), each evaluated into the plan's
  // candidates; the best feasible one (index -1: none, and the plan says so).
  struct Best {
    int index = -1;
    double s = 0.0;
    const PairGeometry* pair = nullptr;
  };
  Best Search(const std::vector<PairGeometry>& pairs) {
    int best = -1;
    double best_s = 0.0;
    const PairGeometry* best_pair = nullptr;
    const auto better = [&](const GripCandidate& c, const GripCandidate& incumbent) {
      if (c.score_m < incumbent.score_m - config.tie_tolerance_m) return true;
      if (c.score_m > incumbent.score_m + config.tie_tolerance_m) return false;
      return std::abs(WrapAngle(c.X_WR.yaw_rad - X_WB.yaw_rad)) <
             std::abs(WrapAngle(incumbent.X_WR.yaw_rad - X_WB.yaw_rad));
    };
    // Every pose of every pair, with its score (known before the pose is evaluated).
    struct Sample {
      double score_m;
      const PairGeometry* pair;
      double s;
    };
    std::vector<Sample> samples;
    const int steps = static_cast<int>(std::floor(config.max_distance_m / config.sample_step_m));
    samples.reserve(pairs.size() * 2 * static_cast<size_t>(steps));
    for (const PairGeometry& pair : pairs) {
      for (int side : {-1, 1}) {
        for (int i = 1; i <= steps; ++i) {
          const double s = side * i * config.sample_step_m;
          samples.push_back(
              {(pair.c + s * pair.f - X_WB.position_m).norm() + pair.cost_m, &pair, s});
        }
      }
    }
    // In score order, a pose scoring worse than the best feasible one (beyond the tie
    // tolerance) cannot win, nor can any after it.
    if (!config.evaluate_all) {
      std::stable_sort(samples.begin(), samples.end(),
                       [](const Sample& a, const Sample& b) { return a.score_m < b.score_m; });
    }
    for (const Sample& sample : samples) {
      if (!config.evaluate_all && best >= 0 &&
          sample.score_m > plan.candidates[best].score_m + config.tie_tolerance_m) {
        break;
      }
      plan.candidates.push_back(Evaluate(*sample.pair, sample.s));
      const GripCandidate& c = plan.candidates.back();
      if (c.feasible && (best < 0 || better(c, plan.candidates[best]))) {
        best = static_cast<int>(plan.candidates.size()) - 1;
        best_s = sample.s;
        best_pair = sample.pair;
      }
    }
    if (best < 0) {
      plan.status = GripStatus::kNoFeasiblePose;
      plan.message = "no pose on any pair's line f passes reach, joint limits and clearance";
    }
    return {best, best_s, best_pair};
  }

  // Between the best sample and its neighbour towards the current pose, if that one is
  // infeasible, the edge of the feasible stretch, found by bisection.
  GripCandidate Refine(const Best& found) const {
    GripCandidate chosen = plan.candidates[found.index];
    for (double direction : {-1.0, 1.0}) {
      const double s_next = found.s + direction * config.sample_step_m;
      GripCandidate next = Evaluate(*found.pair, s_next);
      if (next.feasible || !(next.score_m < chosen.score_m)) continue;
      double feasible_s = found.s, infeasible_s = s_next;
      for (int iteration = 0; iteration < 30; ++iteration) {
        const double mid = 0.5 * (feasible_s + infeasible_s);
        GripCandidate probe = Evaluate(*found.pair, mid);
        if (probe.feasible) {
          feasible_s = mid;
          chosen = probe;
        } else {
          infeasible_s = mid;
        }
      }
    }
    return chosen;
  }

 private:
  // Why no pair: no pair at all; only pairs too wide; pairs whose squeeze line leaves the
  // friction cones; or pairs that leave a hand off its face.
  void SayWhyNoPair(bool any_parallel, bool any_in_span, bool any_outside_cones) {
    char cones_text[160];
    std::snprintf(cones_text, sizeof cones_text,
                  "no pair's squeeze line stays inside both faces' friction cones (friction "
                  "%.2f, safety factor %.2f: cones of %.1f deg)",
                  config.friction, config.friction_safety,
                  std::atan(config.friction / config.friction_safety) * 180.0 / M_PI);
    const std::string cones_message = cones_text;
    if (any_outside_cones && !any_in_span) {
      plan.status = GripStatus::kOutsideFrictionCones, plan.message = cones_message;
    } else if (!any_parallel) {
      plan.status = GripStatus::kNoParallelPair;
      plan.message = "no two grippable faces are parallel";
    } else if (!any_in_span) {
      plan.status = GripStatus::kTooWide;
      plan.message = "every parallel pair is wider than the hands' span";
    } else if (any_outside_cones) {
      plan.status = GripStatus::kOutsideFrictionCones, plan.message = cones_message;
    } else {
      plan.status = GripStatus::kHandOffFace;
      plan.message = "no pair lets both hands land inside their faces";
    }
  }

  // The pair of faces a and b (ab: from a's centre to b's), one line f per placement of its
  // pads at which both lie on their faces at one height, each with its grip's cost.
  void AddPoses(int a, int b, const std::vector<Placement>& placements, const Eigen::Vector2d& ab,
                bool parallel, const FrictionGrip& friction,
                std::vector<PairGeometry>* pairs) const {
    const double full_margin = std::atan(config.friction / config.friction_safety);
    for (const Placement& place : placements) {
      if (place.ha.empty() || place.hb.empty()) continue;
      const double z_lo = std::max(place.ha.lo, place.hb.lo);
      const double z_hi = std::min(place.ha.hi, place.hb.hi);
      if (z_lo > z_hi) continue;
      PairGeometry pair;
      pair.c = 0.5 * (place.at_a + place.at_b);
      pair.at_left = place.at_a, pair.at_right = place.at_b;
      pair.offset_m = place.offset_m;
      pair.f = Eigen::Vector2d(-ab.y(), ab.x());
      pair.left = a;  // fixed per pose below
      pair.right = b;
      pair.z = std::clamp(0.5 * top_z, z_lo, z_hi);
      pair.parallel = parallel;
      pair.cost_m =
          config.margin_weight_m_per_rad * (full_margin - friction.margin_rad) +
          config.squeeze_weight_m_per_n * friction.squeeze_n +
          (std::isfinite(place.offset_m) ? config.centre_offset_weight * place.offset_m : 0.0);
      pairs->push_back(pair);
    }
  }

  // Where the pads of faces a and b go (n_xy the squeeze's direction on the floor): the
  // faces' centres, last; first, with an estimated centre of mass, the pads through it.
  std::vector<Placement> PlacementsOf(const GripFace& fa, const GripFace& fb,
                                      const Eigen::Vector2d& n_xy, const Heights& heights_a,
                                      const Heights& heights_b, double pad_half_width) const {
    // Where the pads go: the faces' centres, or, with an estimated centre of mass, the
    // line through it along the squeeze meeting each face, as far towards it as both pads
    // stay wholly on their faces (the whole way, three quarters, half, a quarter). The
    // faces' centres stay a second choice, whose line's distance from the centre costs
    // centre_offset_weight: the centred pads may be out of the arms' reach.
    std::vector<Placement> placements;
    const Eigen::Vector2d A = fa.centre_W.head<2>(), B = fb.centre_W.head<2>();
    // Both the seen footprint's centroid and the seen faces' centres lean towards the
    // views (what no view saw is missing from both): the deeper of the two, away from the
    // views along the faces, is the estimate of the centre this pair takes.
    bool centroid_deeper = true;
    if (config.mass_centre_W && !config.seen_from_W.empty()) {
      Eigen::Vector2d views = Eigen::Vector2d::Zero();
      for (const auto& v : config.seen_from_W) views += v;
      views /= static_cast<double>(config.seen_from_W.size());
      const Eigen::Vector2d t(-n_xy.y(), n_xy.x()), mid = 0.5 * (A + B);
      centroid_deeper = (*config.mass_centre_W - mid).dot(t) * (views - mid).dot(t) <= 0.0;
    }
    const auto offset_of = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
      if (!config.mass_centre_W) return std::numeric_limits<double>::quiet_NaN();
      if (!centroid_deeper) return 0.0;  // the faces' centres are the estimate
      const Eigen::Vector2d line = (q - p).normalized(), off = *config.mass_centre_W - p;
      return std::abs(line.x() * off.y() - line.y() * off.x());
    };
    if (config.mass_centre_W && centroid_deeper) {
      const Eigen::Vector2d C = *config.mass_centre_W;
      const auto meet = [&](const GripFace& f) {
        const Eigen::Vector2d nf = f.normal_W.head<2>().normalized();
        const double along = n_xy.dot(nf);
        return std::abs(along) < 1e-6
                   ? Eigen::Vector2d(f.centre_W.head<2>())
                   : Eigen::Vector2d(C + ((f.centre_W.head<2>() - C).dot(nf) / along) * n_xy);
      };
      const Eigen::Vector2d to_a = meet(fa) - A, to_b = meet(fb) - B;
      for (const double k : {1.0, 0.75, 0.5, 0.25}) {
        GripFace moved_a = fa, moved_b = fb;
        moved_a.centre_W.head<2>() = A + k * to_a;
        moved_b.centre_W.head<2>() = B + k * to_b;
        const Heights ka = PadHeights(moved_a, pad_half_width, config.hand_margin_m, top_z);
        const Heights kb = PadHeights(moved_b, pad_half_width, config.hand_margin_m, top_z);
        if (!ka.empty() && !kb.empty() && std::max(ka.lo, kb.lo) <= std::min(ka.hi, kb.hi)) {
          const Eigen::Vector2d pa = moved_a.centre_W.head<2>(), pb = moved_b.centre_W.head<2>();
          placements.push_back({pa, pb, ka, kb, offset_of(pa, pb)});
          break;
        }
      }
    }
    placements.push_back({A, B, heights_a, heights_b, offset_of(A, B)});
    return placements;
  }

  // One pose on the pair's line f, s from its centre: both arms' IK, the body's clearance,
  // the arms' clearance.
  GripCandidate Evaluate(const PairGeometry& pair, double s) const {
    GripCandidate candidate;
    const Eigen::Vector2d position = pair.c + s * pair.f;
    const Eigen::Vector2d facing = -pair.f * (s >= 0.0 ? 1.0 : -1.0);  // towards C
    candidate.X_WR = {position, std::atan2(facing.y(), facing.x())};
    candidate.movement_m = (position - X_WB.position_m).norm();
    candidate.score_m = candidate.movement_m + pair.cost_m;
    // Which face is on the robot's left there.
    const Pose2 X_RW = candidate.X_WR.Inverse();
    const Eigen::Vector2d a_R = X_RW * pair.at_left;
    const Eigen::Vector2d b_R = X_RW * pair.at_right;
    const bool a_left = a_R.y() >= b_R.y();
    candidate.face_left = a_left ? pair.left : pair.right;
    candidate.face_right = a_left ? pair.right : pair.left;
    const Eigen::Vector2d left_R = a_left ? a_R : b_R, right_R = a_left ? b_R : a_R;
    if (!config.seen_from_W.empty() &&
        std::none_of(
            config.seen_from_W.begin(), config.seen_from_W.end(),
            [&](const Eigen::Vector2d& v) { return (position - pair.c).dot(v - pair.c) > 0.0; })) {
      candidate.rejected_because = "on the side of the object that no view saw";
      return candidate;
    }
    // Both hands push along AB, the left one towards the right face and the other way round:
    // the two pushes on one line, for a pair that is not parallel the squeeze line inside both
    // cones (pushes along each face's normal would sum sideways, for friction to hold). A
    // parallel pair's hands point along AB too (the paper's); on faces that are not parallel
    // each hand is turned (the wrist yaw) along its face's inward normal, its pad flat on it.
    const Eigen::Vector2d across = (right_R - left_R).normalized();
    double left_yaw = std::atan2(across.y(), across.x());
    double right_yaw = std::atan2(-across.y(), -across.x());
    if (!pair.parallel) {
      const Eigen::Matrix2d R_RW = Rotation2(X_RW.yaw_rad);
      const Eigen::Vector2d in_left = -(R_RW * faces[candidate.face_left].normal_W.head<2>());
      const Eigen::Vector2d in_right = -(R_RW * faces[candidate.face_right].normal_W.head<2>());
      left_yaw = std::atan2(in_left.y(), in_left.x());
      right_yaw = std::atan2(in_right.y(), in_right.x());
    }
    if (Beyond(left_leg, left_R, pair.z)) {
      candidate.rejected_because = "left arm: the target is beyond the leg's reach";
      return candidate;
    }
    const ArmIk left = SolveArm(left_leg, left_R, pair.z, left_yaw, across);
    if (left.face.status != kinematics::IkStatus::kOk) {
      candidate.rejected_because = "left arm: " + left.face.reason;
      return candidate;
    }
    if (Beyond(right_leg, right_R, pair.z)) {
      candidate.rejected_because = "right arm: the target is beyond the leg's reach";
      return candidate;
    }
    const ArmIk right = SolveArm(right_leg, right_R, pair.z, right_yaw, -across);
    int l = -1, r = -1;
    if (right.face.status != kinematics::IkStatus::kOk) {
      candidate.rejected_because = "right arm: " + right.face.reason;
    } else if (!left.reaches_all) {
      candidate.rejected_because = "left arm: cannot reach the approach, past the face or the lift";
    } else if (!right.reaches_all) {
      candidate.rejected_because =
          "right arm: cannot reach the approach, past the face or the lift";
    } else if (ConvexOverlap(kinematics::BodyOutline(robot, candidate.X_WR), footprint_W,
                             config.body_clearance_m)) {
      candidate.rejected_because = "the body would overlap the object";
    } else if ((l = ClearBranch(left_leg, left, candidate.X_WR)) < 0) {
      candidate.rejected_because = "left arm: would pass through the object";
    } else if ((r = ClearBranch(right_leg, right, candidate.X_WR)) < 0) {
      candidate.rejected_because = "right arm: would pass through the object";
    } else {
      candidate.feasible = true;
      candidate.q_left = left.face.solutions[l].q;
      candidate.q_right = right.face.solutions[r].q;
    }
    return candidate;
  }

  // Each arm's IK at its face centre; where the face is reached, also outside it along the
  // hand (the approach), past it, and above it (the lift), each solved once.
  struct ArmIk {
    kinematics::LegIkResult face, approach;
    bool reaches_all = false;
  };
  ArmIk SolveArm(const kinematics::LegModel& leg, const Eigen::Vector2d& at, double z, double yaw,
                 const Eigen::Vector2d& along) const {
    ArmIk arm;
    arm.face = kinematics::SolveLegIk(leg, {at.x(), at.y(), z}, yaw);
    if (arm.face.status != kinematics::IkStatus::kOk) return arm;
    const Eigen::Vector2d out = at - config.approach_clearance_m * along;
    const Eigen::Vector2d past = at + config.reach_past_m * along;
    arm.approach = kinematics::SolveLegIk(leg, {out.x(), out.y(), z}, yaw);
    arm.reaches_all =
        arm.approach.status == kinematics::IkStatus::kOk &&
        kinematics::SolveLegIk(leg, {past.x(), past.y(), z}, yaw).status ==
            kinematics::IkStatus::kOk &&
        kinematics::SolveLegIk(leg, {at.x(), at.y(), z + config.lift_m}, yaw).status ==
            kinematics::IkStatus::kOk;
    return arm;
  }

  // The first branch (elbow up before down) whose links clear the object at the face and,
  // on the same branch, waiting outside it, with the robot at X_WR; -1 if none.
  int ClearBranch(const kinematics::LegModel& leg, const ArmIk& arm, const Pose2& X_WR) const {
    for (size_t b = 0; b < arm.face.solutions.size(); ++b) {
      const auto& s = arm.face.solutions[b];
      if (!s.within_limits ||
          ArmHitsObject(leg, s.q, X_WR, footprint_W, top_z, config.arm_clearance_m)) {
        continue;
      }
      for (const auto& a : arm.approach.solutions) {
        if (a.within_limits && a.elbow_up == s.elbow_up && a.reaching_back == s.reaching_back &&
            !ArmHitsObject(leg, a.q, X_WR, footprint_W, top_z, config.arm_clearance_m)) {
          return static_cast<int>(b);
        }
      }
    }
    return -1;
  }

  // A tip farther from its hip than the whole leg is out of reach, as the IK would find
  // (most poses along f are): said without solving.
  static bool Beyond(const kinematics::LegModel& leg, const Eigen::Vector2d& at, double z) {
    return (Eigen::Vector3d(at.x(), at.y(), z) - leg.p_BH).norm() >
           leg.upper_arm_m + leg.forearm_m + leg.hand_m + 1e-6;
  }

  const std::vector<GripFace>& faces;
  const std::vector<Eigen::Vector2d>& footprint_W;
  const Pose2& X_WB;
  const kinematics::RobotModel& robot;
  const GripPlannerConfig& config;
  GripPlan& plan;
  const kinematics::LegModel& left_leg;
  const kinematics::LegModel& right_leg;
  const double top_z;
};

}  // namespace

GripPlan PlanGrip(const std::vector<GripFace>& faces,
                  const std::vector<Eigen::Vector2d>& footprint_W, const Pose2& X_WB,
                  const kinematics::RobotModel& robot, const GripPlannerConfig& config) {
  ValidateConfig(config);
  if (faces.size() > kMaxGripFaces) {
    throw InputError("grip planner: " + std::to_string(faces.size()) + " faces, at most " +
                     std::to_string(kMaxGripFaces) + " (one object's faces are far fewer)");
  }
  if (robot.left_hand < 0 || robot.right_hand < 0) {
    throw InputError("grip planner: the robot model has no left and right hands");
  }
  GripPlan plan;
  GripSearch search(faces, footprint_W, X_WB, robot, config, plan);
  const std::vector<PairGeometry> pairs = search.Pairs(search.UsableFaces());
  if (pairs.empty()) return plan;
  const GripSearch::Best found = search.Search(pairs);
  if (found.index < 0) return plan;
  const GripCandidate chosen = search.Refine(found);
  plan.status = GripStatus::kOk;
  plan.face_left = chosen.face_left;
  plan.face_right = chosen.face_right;
  plan.X_WR = chosen.X_WR;
  plan.movement_m = chosen.movement_m;
  plan.turn_rad = WrapAngle(chosen.X_WR.yaw_rad - X_WB.yaw_rad);
  plan.q_left = chosen.q_left;
  plan.q_right = chosen.q_right;
  plan.squeeze_line_offset_m = found.pair->offset_m;
  for (const PairQuality& q : plan.pairs) {
    if ((q.face_a == plan.face_left && q.face_b == plan.face_right) ||
        (q.face_b == plan.face_left && q.face_a == plan.face_right)) {
      plan.friction = q.friction;
    }
  }
  return plan;
}

}  // namespace planegrip::planning
