#pragma once

#include <Eigen/Core>
#include <limits>

namespace planegrip {

/// An infinite plane n . p + d = 0 with unit normal n. A detector orients n towards the
/// sensor, so d is then the sensor's distance from the plane (positive).
struct Plane {
  Eigen::Vector3d normal{0.0, 0.0, 1.0};
  double offset_m = 0.0;

  /// Signed distance of p from the plane, positive on the side the normal points to.
  double SignedDistance(const Eigen::Vector3d& p_m) const { return normal.dot(p_m) + offset_m; }
};

/// Running first and second moments of a point set, stored as count, mean and scatter about
/// the mean (numerically stable to merge, unlike raw sums of squares).
struct PointMoments {
  double count = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  ///< sum of (p - mean)(p - mean)^T

  void Add(const Eigen::Vector3d& p);
  void Merge(const PointMoments& other);
  /// The inverse of Merge: takes away `part`, the moments of a subset of these points.
  void Remove(const PointMoments& part);
  /// The mean squared distance of the points from `plane` (0 for no points).
  double MeanSquaredDistance(const Plane& plane) const;
};

/// A least-squares plane through a point set and what it says about its own quality.
struct PlaneFit {
  bool valid = false;  ///< false for fewer than three points or collinear points
  Plane plane;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  double rms_m = 0.0;  ///< RMS point-to-plane distance
  /// Eigenvalues of the point covariance (scatter / count), ascending; [0] is the mean
  /// squared residual, [1] and [2] the spread within the plane.
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  /// Eigenvectors matching `eigenvalues`: column 0 is the normal, 1 and 2 span the plane.
  Eigen::Matrix3d eigenvectors = Eigen::Matrix3d::Identity();
  /// First-order covariance of (n_x, n_y, n_z, d) from the residuals, for fusing planes.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
};

/// Fits the total-least-squares plane to the moments. The normal is oriented so that
/// `viewpoint_m` is on its positive side (the sensor origin, for a detector).
PlaneFit FitPlane(const PointMoments& moments, const Eigen::Vector3d& viewpoint_m);

/// The eigen-structure a plane fit needs of a symmetric positive semi-definite 3 x 3 matrix.
struct SmallestEigenpair {
  bool valid = false;     ///< false when the matrix has rank below 2 (no unique normal)
  double smallest = 0.0;  ///< lambda_0
  double middle = 0.0;    ///< lambda_1
  double largest = 0.0;   ///< lambda_2
  Eigen::Vector3d vector = Eigen::Vector3d::UnitZ();  ///< unit eigenvector of lambda_0
  bool above_limit = false;  ///< lambda_0 exceeds the caller's limit (search stopped)
};

/// lambda_0 by Newton's method on det(M - t I) from t = 0 (monotone: the polynomial is
/// convex below its inflection at trace / 3, above lambda_0), lambda_1 and lambda_2 from the
/// trace and the principal minors, the vector as the largest cross product of two rows of
/// M - lambda_0 I. No trigonometry, so several times faster than a closed-form solver.
/// Accurate to 1e-12 of the largest eigenvalue when lambda_0 is well below lambda_1 (plane
/// fits) and to about 1e-10 when they nearly coincide, where Newton converges only linearly.
/// Every iterate is a lower bound of lambda_0, so the search stops early, with
/// `above_limit` set and `valid` false, once lambda_0 is known to exceed `stop_above`.
/// After `max_iterations`, `smallest` is the last (lower-bound) iterate. With
/// `relative_tolerance` > 0 the search also stops once a step is below that fraction of the
/// iterate: Newton's convergence is quadratic, so 1e-4 leaves lambda_0 within about 1e-8 of
/// itself and the vector within about 1e-8 lambda_0 / lambda_1 rad, two steps fewer.
SmallestEigenpair ComputeSmallestEigenpair(
    const Eigen::Matrix3d& m, double stop_above = std::numeric_limits<double>::infinity(),
    int max_iterations = 64, double relative_tolerance = 0.0);

/// Angle in radians between two planes' normals, ignoring their orientation (0..pi/2).
double UnorientedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace planegrip
