#pragma once

#include <vector>

#include "planegrip/perception/object_estimator.hpp"

namespace planegrip::mapping {

/// Settings of the plane map. Lengths in metres, angles in radians.
struct PlaneMapConfig {
  double normal_tolerance_rad = 10.0 * M_PI / 180.0;  ///< the same plane: normals within
  double offset_tolerance_m = 0.02;                   ///< and offsets within
  double outline_gap_m = 0.05;                        ///< and outlines this close
};

/// A plane of the map: the fused plane and which views saw it.
struct MapPlane {
  perception::WorldPlane plane;
  std::vector<int> views;
};

/// Planes of several views fused in W (paper, Section 6.2: "the planes detected at three
/// observation points were integrated"). A view's plane joins a map plane when normals,
/// offsets and outlines agree; the fused normal and offset are area-weighted, the outline is
/// the convex hull of both in the plane.
class PlaneMap {
 public:
  explicit PlaneMap(const PlaneMapConfig& config = {});

  /// Adds the planes of one view (in W). Returns, for each, the index of its map plane.
  std::vector<int> Add(const std::vector<perception::WorldPlane>& planes, int view);

  const std::vector<MapPlane>& planes() const { return planes_; }
  /// The fused planes, in the form the object estimate takes.
  std::vector<perception::WorldPlane> WorldPlanes() const;

 private:
  PlaneMapConfig config_;
  std::vector<MapPlane> planes_;
};

}  // namespace planegrip::mapping
