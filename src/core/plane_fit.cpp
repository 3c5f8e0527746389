#include "planegrip/core/plane.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace planegrip {

void PointMoments::Add(const Eigen::Vector3d& p) {
  count += 1.0;
  const Eigen::Vector3d delta = p - mean;
  mean += delta / count;
  scatter += delta * (p - mean).transpose();
}

void PointMoments::Merge(const PointMoments& other) {
  if (other.count <= 0.0) return;
  if (count <= 0.0) {
    *this = other;
    return;
  }
  const double total = count + other.count;
  const double share = other.count / total;  // one division
  const Eigen::Vector3d delta = other.mean - mean;
  scatter += other.scatter + (count * share) * delta * delta.transpose();
  mean += delta * share;
  count = total;
}

void PointMoments::Remove(const PointMoments& part) {
  if (part.count <= 0.0) return;
  const double rest = count - part.count;
  if (rest <= 0.0) {
    *this = PointMoments{};
    return;
  }
  const Eigen::Vector3d rest_mean = (count * mean - part.count * part.mean) / rest;
  const Eigen::Vector3d delta = part.mean - rest_mean;
  scatter -= part.scatter + (rest * part.count / count) * delta * delta.transpose();
  mean = rest_mean;
  count = rest;
}

double PointMoments::MeanSquaredDistance(const Plane& plane) const {
  if (count <= 0.0) return 0.0;
  const double at_mean = plane.SignedDistance(mean);
  return plane.normal.dot(scatter * plane.normal) / count + at_mean * at_mean;
}

PlaneFit FitPlane(const PointMoments& moments, const Eigen::Vector3d& viewpoint_m) {
  PlaneFit fit;
  if (moments.count < 3.0) return fit;
  const Eigen::Matrix3d covariance = moments.scatter / moments.count;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  if (solver.info() != Eigen::Success) return fit;
  fit.eigenvalues = solver.eigenvalues().cwiseMax(0.0);
  fit.eigenvectors = solver.eigenvectors();
  // Collinear points span no plane.
  if (fit.eigenvalues(1) <= 1e-12 * std::max(1.0, fit.eigenvalues(2))) return fit;
  Eigen::Vector3d normal = fit.eigenvectors.col(0).normalized();
  if (normal.dot(viewpoint_m - moments.mean) < 0.0) {
    normal = -normal;
    fit.eigenvectors.col(0) = normal;
  }
  fit.valid = true;
  fit.plane.normal = normal;
  fit.plane.offset_m = -normal.dot(moments.mean);
  fit.centroid_m = moments.mean;
  fit.rms_m = std::sqrt(fit.eigenvalues(0));

  // Normal covariance: sigma^2 / N * sum_i e_i e_i^T / lambda_i over the in-plane directions;
  // offset d = -n . c, so var(d) = sigma^2 / N + c^T S_n c and cov(n, d) = -S_n c.
  const double sigma2 = fit.eigenvalues(0);
  Eigen::Matrix3d normal_cov = Eigen::Matrix3d::Zero();
  for (int i = 1; i < 3; ++i) {
    const Eigen::Vector3d e = fit.eigenvectors.col(i);
    normal_cov += e * e.transpose() * (sigma2 / (moments.count * fit.eigenvalues(i)));
  }
  const Eigen::Vector3d c = moments.mean;
  fit.covariance.topLeftCorner<3, 3>() = normal_cov;
  fit.covariance.topRightCorner<3, 1>() = -normal_cov * c;
  fit.covariance.bottomLeftCorner<1, 3>() = (-normal_cov * c).transpose();
  fit.covariance(3, 3) = sigma2 / moments.count + c.dot(normal_cov * c);
  return fit;
}

SmallestEigenpair ComputeSmallestEigenpair(const Eigen::Matrix3d& m, double stop_above,
                                           int max_iterations, double relative_tolerance) {
  SmallestEigenpair result;
  const double a = m(0, 0), b = m(1, 1), c = m(2, 2);
  const double d = m(0, 1), e = m(1, 2), f = m(0, 2);
  // det(M - t I) = -t^3 + trace t^2 - minors t + det.
  const double trace = a + b + c;
  const double minors = a * b + b * c + a * c - d * d - e * e - f * f;
  const double det = a * (b * c - e * e) - d * (d * c - e * f) + f * (d * e - b * f);
  if (!(trace > 0.0) || !(minors > 1e-12 * trace * trace)) return result;  // rank < 2
  // Newton from below rises monotonically; it has converged when a step no longer rises
  // (rounding), or is below 1e-13 of the trace.
  double t = 0.0;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const double p = ((-t + trace) * t - minors) * t + det;
    const double slope = (-3.0 * t + 2.0 * trace) * t - minors;  // negative below lambda_0
    if (!(slope < 0.0)) break;
    const double step = -p / slope;
    if (!(step > 1e-13 * trace)) {
      if (step > 0.0) t += step;
      break;
    }
    t += step;
    if (t > stop_above) {
      result.smallest = t;
      result.above_limit = true;
      return result;
    }
    if (step <= relative_tolerance * t) break;
  }
  result.smallest = std::max(0.0, t);
  // lambda_1 + lambda_2 = trace - lambda_0; lambda_1 lambda_2 = minors - lambda_0 (sum).
  const double sum = trace - result.smallest;
  const double product = std::max(0.0, minors - result.smallest * sum);
  const double root = std::sqrt(std::max(0.0, 0.25 * sum * sum - product));
  result.largest = 0.5 * sum + root;
  result.middle = result.largest > 0.0 ? product / result.largest : 0.0;
  const Eigen::Matrix3d shifted = m - result.smallest * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d c01 = shifted.row(0).cross(shifted.row(1)).transpose();
  const Eigen::Vector3d c02 = shifted.row(0).cross(shifted.row(2)).transpose();
  const Eigen::Vector3d c12 = shifted.row(1).cross(shifted.row(2)).transpose();
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  const Eigen::Vector3d& best = n01 >= n02 ? (n01 >= n12 ? c01 : c12) : (n02 >= n12 ? c02 : c12);
  const double norm = best.norm();
  if (!(norm > 0.0)) return result;
  result.vector = best * (1.0 / norm);
  result.valid = true;
  return result;
}

double UnorientedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double cosine = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, cosine));
}

}  // namespace planegrip
