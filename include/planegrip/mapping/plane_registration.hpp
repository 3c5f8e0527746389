#pragma once

#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/mapping/plane_map.hpp"

namespace planegrip::mapping {

/// Settings of the registration of a view's planes to the map. Lengths in metres, angles in
/// radians; the sigmas are the measurement's standard deviations, which weigh it.
struct RegistrationConfig {
  double normal_tolerance_rad = 10.0 * M_PI / 180.0;   ///< a match: normals within
  double offset_tolerance_m = 0.10;                    ///< offsets within (odometry's error)
  double upright_tolerance_rad = 20.0 * M_PI / 180.0;  ///< planes used: this close to upright
  double max_turn_rad = 8.0 * M_PI / 180.0;            ///< larger corrections are refused
  double max_shift_m = 0.20;
  double plane_sigma_m = 0.003;  ///< a face's offset along its normal
  double edge_sigma_m = 0.006;   ///< a face's edge along the face (about two pixels at 0.5 m)
  /// A lone edge (the face's other end cut) this far from the map's is not the same edge;
  /// two ends that agree on the face's width may be as far as max_shift_m.
  double edge_tolerance_m = 0.08;
  double min_edge_face_area_m2 = 0.01;  ///< smaller planes (pieces of a face) give no edges
  double normal_sigma_rad = 0.5 * M_PI / 180.0;  ///< a face's normal, about the vertical
  /// A direction the matched faces fix less well than this (its standard deviation) is not
  /// corrected: odometry's estimate stands there (a face seen alone, its edges cut).
  double max_std_m = 0.02;
};

/// An end of a matched face that both the view and the map saw as an edge (no image side).
struct EdgeMatch {
  int view_plane = 0;     ///< the face's index among the view's planes
  bool high_end = false;  ///< the end farther along the face (AlongFace), else the nearer
  double residual_m = 0;  ///< the map's end less the view's, along the face, after the turn
  bool used = false;      ///< a measurement of the shift (kept by the least squares)
};

/// A planar correction of a view's pose: p_W' = delta * p_W for its planes.
struct PoseCorrection {
  bool valid = false;
  Pose2 delta;      ///< identity when not valid
  int matches = 0;  ///< upright planes matched to the map
  int edges = 0;    ///< face edges (an outline's end that is no image side) matched
  /// The shift's covariance (m^2, in W's x and y) about the pivot, and the turn's standard
  /// deviation: what the matched faces and edges allow, by their sigmas.
  Eigen::Matrix2d shift_covariance = Eigen::Matrix2d::Zero();
  double turn_std_rad = 0.0;
  /// A direction (unit, in W) the matches do not fix: the correction leaves it alone (zero
  /// when both directions are fixed; with no fixed direction, the shift is refused whole).
  Eigen::Vector2d refused_along = Eigen::Vector2d::Zero();
  int fixed_directions = 0;             ///< 0, 1 or 2 directions of the shift fixed
  std::string refusal;                  ///< why it is not valid ("" when it is)
  std::vector<EdgeMatch> edge_matches;  ///< every end both saw as an edge, used or not
};

/// Registers the upright planes of a view (in the believed W) to the map's: the turn that
/// aligns their normals (weighted by area), about `pivot_W` (the robot: so that what no face
/// fixes stays odometry's error, not a lever's), then the shift by weighted least squares
/// from two kinds of measurement: each matched face's offset along its normal, and each of
/// its outline's ends along the face where both the view and the map saw an edge (not an
/// image side). A direction those fix worse than max_std_m is not corrected; a correction
/// above max_turn_rad or max_shift_m is refused, as is one with no match.
PoseCorrection RegisterToMap(const PlaneMap& map, const std::vector<perception::WorldPlane>& view,
                             const Eigen::Vector2d& pivot_W, const RegistrationConfig& config);

/// The planes moved by a planar correction.
std::vector<perception::WorldPlane> Apply(const PoseCorrection& correction,
                                          const std::vector<perception::WorldPlane>& planes);

}  // namespace planegrip::mapping
