#pragma once

#include <vector>

#include "planegrip/core/pose.hpp"
#include "planegrip/mapping/plane_map.hpp"

namespace planegrip::mapping {

/// Settings of the registration of a view's planes to the map.
struct RegistrationConfig {
  double normal_tolerance_rad = 10.0 * M_PI / 180.0;  ///< a match: normals within
  double offset_tolerance_m = 0.05;                   ///< offsets within (odometry's error)
  double upright_tolerance_rad = 20.0 * M_PI / 180.0; ///< planes used: this close to upright
  double max_turn_rad = 5.0 * M_PI / 180.0;           ///< larger corrections are refused
  double max_shift_m = 0.10;
};

/// A planar correction of a view's pose: p_W' = delta * p_W for its planes.
struct PoseCorrection {
  bool valid = false;
  Pose2 delta;      ///< identity when not valid
  int matches = 0;  ///< upright planes matched to the map
  bool constrained_x = false, constrained_y = false;  ///< which directions the planes fix
};

/// Registers the upright planes of a view (in the believed W) to the map's: the turn that
/// aligns their normals (area-weighted), about `pivot_W`, then the shift that puts each on
/// its map plane, by least squares with damping so that directions no plane observes stay
/// where odometry put them (a front face alone fixes only the motion along its normal).
PoseCorrection RegisterToMap(const PlaneMap& map, const std::vector<perception::WorldPlane>& view,
                             const Eigen::Vector2d& pivot_W, const RegistrationConfig& config);

/// The planes moved by a planar correction.
std::vector<perception::WorldPlane> Apply(const PoseCorrection& correction,
                                          const std::vector<perception::WorldPlane>& planes);

}  // namespace planegrip::mapping
