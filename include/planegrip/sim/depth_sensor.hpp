#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "planegrip/sensor/camera_model.hpp"
#include "planegrip/sensor/organized_cloud.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::sim {

/// A convex solid as half-spaces n . p + d <= 0 (unit n pointing out), in W.
struct ConvexSolid {
  std::vector<Eigen::Vector4d> planes;  ///< (n_x, n_y, n_z, d)
  int id = 0;                           ///< reported for the surfaces it shows
};

/// The object of a scene as a convex solid (a polyhedron's points through their 3-D hull).
ConvexSolid ObjectSolid(const ObjectSpec& object, int id = 2);
/// An oriented box (a robot part), X_WP its centre and axes, `size` its side lengths.
ConvexSolid BoxSolid(const Eigen::Isometry3d& X_WP, const Eigen::Vector3d& size, int id);

/// Ray cast against the floor (z = 0) and the solids. Returns the distance along the unit
/// ray, or infinity; `surface` gets 1 for the floor, a solid's id, or 0; `normal` the
/// surface normal there; `face` the index of the solid's plane that was hit (-1 for the floor
/// or nothing; for BoxSolid: 0 -x, 1 +x, 2 -y, 3 +y, 4 -z, 5 +z of the box).
double CastRay(const std::vector<ConvexSolid>& solids, bool floor, const Eigen::Vector3d& o,
               const Eigen::Vector3d& direction, int* surface = nullptr,
               Eigen::Vector3d* normal = nullptr, int* face = nullptr);

/// The faults of a time-of-flight sensor (defaults: a pmd pico flex class sensor).
struct TofNoiseConfig {
  double constant_sigma_m = 0.001;  ///< depth noise floor
  double relative_sigma = 0.01;     ///< plus this fraction of the distance (about 1 %)
  double min_range_m = 0.10;        ///< nearer: no return
  double max_range_m = 4.0;         ///< farther: no return
  double grazing_limit_rad = 80.0 * M_PI / 180.0;  ///< steeper incidence: no return
  double edge_jump_m = 0.04;  ///< a neighbour this much farther or nearer is a depth edge
  double flying_pixel_probability = 0.5;  ///< an edge pixel mixes the two depths this often
  bool enabled = true;  ///< false: exact depth, no faults (range limits still hold)
};

/// Renders depth images as a time-of-flight camera would: planar depth in millimetres
/// (16-bit, 0 = no return), ray cast from the camera frame C at X_WC (X right, Y down, Z
/// along the axis) against the floor and the solids.
class SimulatedDepthSensor {
 public:
  /// Throws InputError for an invalid camera or noise setting.
  SimulatedDepthSensor(const sensor::PinholeCamera& camera, const TofNoiseConfig& noise);

  /// One frame; `rng` makes it reproducible. `surfaces` (optional) gets each pixel's surface
  /// before faults (0 none, 1 floor, else the solid's id).
  sensor::DepthImage Render(const std::vector<ConvexSolid>& solids, const Eigen::Isometry3d& X_WC,
                            std::mt19937* rng, std::vector<int>* surfaces = nullptr) const;

  const sensor::PinholeCamera& camera() const { return camera_; }

 private:
  sensor::PinholeCamera camera_;
  TofNoiseConfig noise_;
};

}  // namespace planegrip::sim
