#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "planegrip/core/plane.hpp"
#include "planegrip/core/pose.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/sensor/organized_cloud.hpp"

namespace planegrip::perception {

/// A detected plane in the world frame W.
struct WorldPlane {
  Plane plane;  ///< unit normal towards the sensor that saw it (out of the object)
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> hull_W;
  double area_m2 = 0.0;
  int pixels = 0;
  /// Whether the outline's ends along AlongFace() (lo: its smallest coordinate, hi: its
  /// largest) were cut by the image's sides: there the surface may go on beyond the view,
  /// and the end is not the face's edge.
  bool cut_lo = false, cut_hi = false;
  /// The face's ends along AlongFace() measured from its pixels clear of the floor (see
  /// MeasureFaceEnds); without them (has_ends false) the outline's ends stand for them.
  bool has_ends = false;
  Eigen::Vector3d end_lo_W = Eigen::Vector3d::Zero(), end_hi_W = Eigen::Vector3d::Zero();
};

/// The horizontal direction in a plane, (-n_y, n_x) normalised (any unit vector for a level
/// plane): an upright face's ends lie along it.
Eigen::Vector2d AlongFace(const Eigen::Vector3d& normal);
/// The smallest and largest coordinate of `plane`'s outline along `along` (in the floor plane).
Eigen::Vector2d ExtentAlong(const WorldPlane& plane, const Eigen::Vector2d& along);
/// The same for the face's measured ends where it has them, else its outline's.
Eigen::Vector2d EndsAlong(const WorldPlane& plane, const Eigen::Vector2d& along);

/// The ends of each upright plane (normal within 20 deg of level) along AlongFace(), from its
/// pixels at least `min_height_m` above the floor (z = 0 in W): per image row its outermost
/// labelled pixels, followed outwards over pixels that lie on its plane (within the detector's
/// pixel distance) and are unlabelled or a piece's (another upright plane within 10 deg: the
/// detector leaves parts of a face unlabelled, and splits a noisy one), and of those the
/// rows' outer quartile. An upright face's outline reaches
/// past its ends at the bottom, where floor pixels along the crease join it (from an oblique
/// view, tens of millimetres past the corner), and single pixels mixed with the background
/// stray outside its sides: its ends so measured are where its edges are. `planes` are
/// PlanesInWorld(detection, X_WC), in that order.
void MeasureFaceEnds(const PlaneDetection& detection, const sensor::OrganizedCloud& cloud,
                     const Eigen::Isometry3d& X_WC, const PlaneDetectorConfig& detector,
                     double min_height_m, std::vector<WorldPlane>* planes);

/// The planes of `detection` (camera frame C) in W, for a camera at X_WC.
std::vector<WorldPlane> PlanesInWorld(const PlaneDetection& detection,
                                      const Eigen::Isometry3d& X_WC);

/// The smallest distance between the outlines' vertices of two planes, metres.
double OutlineGap(const WorldPlane& a, const WorldPlane& b);

/// Settings of the object estimate. Lengths in metres, angles in radians.
struct ObjectEstimatorConfig {
  double level_tolerance_rad = 10.0 * M_PI / 180.0;     ///< a floor is this close to level
  double floor_height_tolerance_m = 0.05;               ///< and this close to z = 0
  double vertical_tolerance_rad = 20.0 * M_PI / 180.0;  ///< a front face this close to upright
  double min_face_area_m2 = 0.002;                      ///< smaller planes are not faces
  double max_object_height_m = 1.0;                     ///< faces above this are not the object's
  double cluster_gap_m = 0.05;  ///< faces whose outlines come this close belong together
};

enum class ObjectStatus {
  kNoFloor,      ///< no level plane near z = 0
  kNoObject,     ///< nothing stands on the floor
  kNoFrontFace,  ///< no upright face towards the observer
  kOk,
};
std::string to_string(ObjectStatus status);

/// The object as the paper's Section 4.1 needs it from the first view, and its faces.
struct ObjectEstimate {
  ObjectStatus status = ObjectStatus::kNoFloor;
  int floor = -1;          ///< index into the planes
  std::vector<int> faces;  ///< the object's planes
  int front = -1;          ///< its face towards the observer
  /// The object's left and right end points as the observer sees it (paper, Fig. 3): its
  /// extremes across the line of sight, the nearest of near-ties (for a box seen square on,
  /// the front face's ends; for a prism, its outline's extremes).
  Eigen::Vector2d l_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d r_W = Eigen::Vector2d::Zero();
  double top_z_m = 0.0, bottom_z_m = 0.0;
  double width_m = 0.0, height_m = 0.0;      ///< W = |l - r|, H_o = top - bottom
  std::vector<Eigen::Vector2d> footprint_W;  ///< outline of its faces on the floor
};

/// Finds the floor (the largest level plane near z = 0), the object's faces (planes above it,
/// clustered around the front face: the upright face most facing the observer at X_WB), its
/// left and right end points, top and bottom, width and height.
ObjectEstimate EstimateObject(const std::vector<WorldPlane>& planes, const Pose2& X_WB,
                              const ObjectEstimatorConfig& config);

/// Settings of the footprint's bound.
struct FootprintBoundConfig {
  /// Each view's silhouette lines are moved out by this much (a face seen at a grazing
  /// angle and not detected can reach past the seen outline's extreme).
  double silhouette_margin_m = 0.02;
  /// Each face's plane, by this (as ObjectEstimate's footprint: a degree of error in the
  /// normal; the hands go to the faces, so no more).
  double face_margin_m = 0.01;
  /// Where no view closes the bound: at most this far from the seen outline's centre.
  double max_size_m = 0.6;
};

/// What the views tell of the object's footprint, a convex object's: the part seen, and a
/// convex polygon the whole of it lies within.
struct FootprintBound {
  std::vector<Eigen::Vector2d> seen_W;   ///< the seen faces' outline (ObjectEstimate's footprint)
  std::vector<Eigen::Vector2d> bound_W;  ///< counter-clockwise; contains seen_W
  /// Whether the views and faces alone close the bound (else max_size_m's square does, too).
  bool closed = false;
  double unseen_area_m2 = 0.0;  ///< bound's area less the seen outline's
};

/// Bounds the footprint of the object `estimate` found among `planes`: it lies behind every
/// upright face's plane (the object is convex), and inside every view's silhouette, the two
/// lines from the sensor at `sensors_W` through the seen outline's extremes as that sensor
/// sees them (floor was seen beyond them; the views are planned to see the object whole).
/// What the object hides from every view is inside the bound, outside the seen outline.
FootprintBound BoundFootprint(const std::vector<WorldPlane>& planes, const ObjectEstimate& estimate,
                              const std::vector<Eigen::Vector2d>& sensors_W,
                              const FootprintBoundConfig& config);

}  // namespace planegrip::perception
