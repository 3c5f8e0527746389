#pragma once

// Random plane-like point covariances for the eigen-solver tests: a random rotation and
// eigenvalues from flat (1e-9) to round (about 1).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace planegrip::testing {

/// A rotation from a random (normalized) quaternion.
inline Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  return Eigen::Quaterniond(uniform(rng), uniform(rng), uniform(rng), uniform(rng))
      .normalized()
      .toRotationMatrix();
}

/// Ascending-ish eigenvalues of a plane-like shape: the smallest 1e-9 to 1, the others about
/// 0.2 and 0.5-0.9.
inline Eigen::Vector3d RandomPlaneLikeEigenvalues(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_real_distribution<double> log_scale(-9.0, 0.0);
  return Eigen::Vector3d(std::pow(10.0, log_scale(rng)), 0.2 + uniform(rng) * 0.1,
                         0.5 + uniform(rng) * 0.4);
}

}  // namespace planegrip::testing
