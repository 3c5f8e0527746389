#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/kinematics/robot_model.hpp"

namespace planegrip::planning {

/// A plane of the object that could be gripped, in the world frame W.
struct GripFace {
  std::string id;                                       ///< a name or index, for reports
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();  ///< unit, pointing out of the object
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> hull_W;  ///< its outline, in the plane
  double area_m2 = 0.0;
};

/// Settings of the grip planner (paper, Section 3.3). Lengths in metres, angles in radians.
struct GripPlannerConfig {
  double parallel_tolerance_rad = 10.0 * M_PI / 180.0;    ///< normals same or opposite within
  double horizontal_tolerance_rad = 30.0 * M_PI / 180.0;  ///< a face this close to level is
                                                          ///< horizontal: left out
  double min_area_m2 = 0.004;                             ///< smaller faces cannot be gripped
  double max_span_m = 0.55;                               ///< the hands' span (paper: 550 mm)
  double min_separation_m = 0.03;  ///< parallel planes closer than this (along their normal)
                                   ///< are one surface in pieces: nothing to squeeze
  double across_tolerance_rad = 20.0 * M_PI / 180.0;  ///< the line between the centres must
                                                      ///< run along the normals within this
  double sample_step_m = 0.01;                        ///< spacing of the poses R along f
  double max_distance_m = 1.0;     ///< R sampled up to this far from C, on both sides
  double hand_margin_m = 0.01;     ///< a tip must land this far inside its face's outline
  double body_clearance_m = 0.0;   ///< kept between the body and the object's footprint
  double tie_tolerance_m = 0.001;  ///< movements this close are tied; the smaller turn wins
  /// Each hand must also reach these, from R: its tip this far outside its face centre, along
  /// the hand (where it waits before closing; 0 leaves the check out), and this far above it
  /// (the lift).
  double approach_clearance_m = 0.04;
  double lift_m = 0.06;
  /// And this far past its face centre, along the hand: the margin for closing onto a face
  /// that is nearer than the map says. The paper plans without it (Section 6.1, 0 here); the
  /// mission plans with it (MissionConfig).
  double reach_past_m = 0.0;
  /// The arms' upper arms and forearms (their axes) keep this far from the object's volume
  /// (its footprint up to the highest point of the faces' outlines), at the grip and on the
  /// approach. The hands are left out: they are meant to touch.
  double arm_clearance_m = 0.015;
  /// Where the object was seen from (W). When given, R must be on a side of the object a view
  /// saw: (R - C).(v - C) > 0 for some v. Behind the object the map has no faces, so a body
  /// there could stand in the object.
  std::vector<Eigen::Vector2d> seen_from_W;
  /// Where the object's centre of mass stands on the floor, as the robot estimates it (the
  /// mission gives the seen footprint's centroid). Set: each pair's pads move along their
  /// faces so that the squeeze line passes through it (as far as both pads stay wholly on
  /// their faces), and the weight has no moment about the line to tip the object in the
  /// hands. Unset: the pads go to the faces' centres (the paper's).
  std::optional<Eigen::Vector2d> mass_centre_W;
  /// With mass_centre_W, each metre of a squeeze line's distance from it costs this many
  /// metres of travel: the centred pads win unless the arms cannot reach them.
  double centre_offset_weight = 3.0;
  /// The friction coefficient the robot believes its pads have on the object, the safety
  /// factor it grips with (the cones' half-angle is atan(friction / friction_safety)), and
  /// the object's mass it plans the squeeze for: what the robot is told, not the scene's truth.
  double friction = 0.5;
  double friction_safety = 1.5;
  double believed_mass_kg = 0.5;
  /// A pair's score adds to the robot's movement (m) what its grip costs: each radian of
  /// friction margin it lacks against a parallel pair's, and each newton of squeeze a hand
  /// needs for the believed weight. Parallel pairs all cost the same: movement decides, as in
  /// the paper. The defaults: a degree of margin is worth 8.7 mm of travel, a newton 5 mm.
  double margin_weight_m_per_rad = 0.5;
  double squeeze_weight_m_per_n = 0.005;
  /// Evaluate every pose of every pair (true: the candidates show all of them, as the paper's
  /// Fig. 10 does), or the poses in the order of their score, stopping once no pose left can
  /// beat the best feasible one (false: the same plan, far fewer poses; the mission's way).
  bool evaluate_all = true;
};

/// Two flat hands squeezing an object between two faces hold it by friction when the line
/// between the contacts lies inside both faces' friction cones.
struct FrictionGrip {
  bool holds = false;  ///< inside both cones (with the safety factor)
  double deviation_rad =
      0.0;                  ///< beta: the larger angle between the line and a face's inward normal
  double margin_rad = 0.0;  ///< atan(mu / safety) - beta: the angle left inside the cones
  /// Each hand's push (normal force, N) that holds the weight: with the pushes along the
  /// inward normals and the line at beta to each, friction must carry the half weight and
  /// the push's part along the other face, N tan(beta): (m g / 2) / sqrt(mu'^2 - tan^2 beta),
  /// mu' = mu / safety. Infinite when it does not hold.
  double squeeze_n = 0.0;
  Eigen::Vector2d line = Eigen::Vector2d::UnitX();  ///< the squeeze line, from a to b (floor plane)
};
/// For faces with outward normals `normal_a` and `normal_b`: the horizontal squeeze line
/// that leans equally on both (along n_b - n_a), and what it holds by (`config`'s friction,
/// safety factor and believed mass). Parallel faces: beta 0, the whole cone is margin.
FrictionGrip FrictionGripOf(const Eigen::Vector3d& normal_a, const Eigen::Vector3d& normal_b,
                            const GripPlannerConfig& config);

/// A pair of faces the planner considered, with what a grip on it would hold by.
struct PairQuality {
  int face_a = -1, face_b = -1;
  FrictionGrip friction;
};

/// Throws InputError naming the setting when one is out of range.
void ValidateConfig(const GripPlannerConfig& config);

/// Whether the leg at joint angles q, on the robot standing at X_WB, brings its upper arm or
/// forearm within `clearance_m` of the object's volume: the prism over `footprint_W` (convex)
/// from the floor to `top_z_m`.
bool ArmHitsObject(const kinematics::LegModel& leg, const std::array<double, 4>& q,
                   const Pose2& X_WB, const std::vector<Eigen::Vector2d>& footprint_W,
                   double top_z_m, double clearance_m);

enum class GripStatus {
  kNoParallelPair,        ///< no two grippable faces are parallel
  kTooWide,               ///< parallel pairs exist, but all are wider than the hands' span
  kHandOffFace,           ///< every pair within the span leaves a hand off its face
  kOutsideFrictionCones,  ///< or its squeeze line leaves the faces' friction cones
  kNoFeasiblePose,        ///< no pose R on any pair's line f passes reach, limits and clearance
  kOk,
};
std::string to_string(GripStatus status);

/// One pose R considered.
struct GripCandidate {
  int face_left = -1;  ///< index into the faces: the one the left hand takes
  int face_right = -1;
  Pose2 X_WR;  ///< the robot's pose on the line f, facing along it
  double movement_m = 0.0;
  double score_m = 0.0;  ///< movement plus the pair's grip cost (GripPlannerConfig's weights)
  bool feasible = false;
  std::string rejected_because;  ///< empty when feasible
  std::array<double, 4> q_left{}, q_right{};
};

struct GripPlan {
  GripStatus status = GripStatus::kNoParallelPair;
  std::string message;
  int face_left = -1, face_right = -1;
  Pose2 X_WR;
  double movement_m = 0.0;  ///< straight-line travel of the robot centre
  double turn_rad = 0.0;    ///< heading change, the tie-break
  std::array<double, 4> q_left{}, q_right{};
  std::vector<GripCandidate> candidates;    ///< every pose considered, in order
  std::vector<std::string> pairs_rejected;  ///< pairs left out before sampling, and why
  std::vector<PairQuality> pairs;           ///< each pair within the span, and its friction grip
  FrictionGrip friction;                    ///< the chosen pair's
  /// The chosen squeeze line's distance from config.mass_centre_W (m), NaN when unset.
  double squeeze_line_offset_m = std::numeric_limits<double>::quiet_NaN();
};

/// Plans the grip: candidate pairs of parallel faces, or of faces whose squeeze line lies
/// inside both friction cones (horizontal and small faces left out, separation within the
/// span); for each, the line AB between the face centres on the floor, the line f through its
/// midpoint C perpendicular to it, poses R sampled along f on both sides of C facing C, and
/// inverse kinematics for both hands to their face centres at one height, the hands pointing
/// along AB for a parallel pair and, for one that is not, each along its face's inward normal
/// (its pad flat on the face; both still push along AB, the squeeze line). R is feasible when
/// both arms have a solution within limits (at the face centres, and at the approach and lift
/// points), the body clears `footprint_W` (the object's outline on the floor) and the arms
/// clear the object's volume. Each pad must lie wholly on its face's seen outline (its centre
/// with the margin, its side edges inside), and both hands grip at the height nearest half
/// the object's top where both pads do. The feasible R
/// with the lowest score wins (the movement from `X_WB`, its translation, plus the pair's grip
/// cost; the smaller turn breaks ties), refined by bisection to the edge of the feasible stretch.
///
/// The most faces PlanGrip takes: every pair is tried, with a few hundred poses each (64 faces
/// are 2016 pairs, under a second; 256 took 8 s and 1.5 GB). InputError above it.
constexpr size_t kMaxGripFaces = 64;
GripPlan PlanGrip(const std::vector<GripFace>& faces,
                  const std::vector<Eigen::Vector2d>& footprint_W, const Pose2& X_WB,
                  const kinematics::RobotModel& robot, const GripPlannerConfig& config);

}  // namespace planegrip::planning
