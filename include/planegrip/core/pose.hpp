#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace planegrip {

/// Counter-clockwise rotation by `angle_rad` about +Z, as a 2 x 2 matrix (R(theta) of the
/// paper).
inline Eigen::Matrix2d Rotation2(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * M_PI);
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

/// A pose on the floor plane: position in metres and heading in radians, measured from +X
/// towards +Y. X_AB maps points of frame B into frame A.
struct Pose2 {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;

  /// Unit vector of the heading.
  Eigen::Vector2d Heading() const { return {std::cos(yaw_rad), std::sin(yaw_rad)}; }
  /// p_A = X_AB * p_B.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p_B) const {
    return position_m + Rotation2(yaw_rad) * p_B;
  }
  /// X_AC = X_AB * X_BC.
  Pose2 operator*(const Pose2& X_BC) const {
    return {*this * X_BC.position_m, WrapAngle(yaw_rad + X_BC.yaw_rad)};
  }
  /// X_BA from X_AB.
  Pose2 Inverse() const { return {-(Rotation2(-yaw_rad) * position_m), WrapAngle(-yaw_rad)}; }
};

/// The floor pose as a 3-D transform: a turn about Z and a shift in the floor plane (z = 0).
inline Eigen::Isometry3d ToIsometry3(const Pose2& X_AB) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(X_AB.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() << X_AB.position_m, 0.0;
  return X;
}

}  // namespace planegrip
