#include "planegrip/core/plane.hpp"

#include <Eigen/Eigenvalues>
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
  const Eigen::Vector3d delta = other.mean - mean;
  scatter += other.scatter + (count * other.count / total) * delta * delta.transpose();
  mean += delta * (other.count / total);
  count = total;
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

double UnorientedAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double cosine = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, cosine));
}

}  // namespace planegrip
