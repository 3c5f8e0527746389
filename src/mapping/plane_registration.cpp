#include "planegrip/mapping/plane_registration.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace planegrip::mapping {
namespace {

Eigen::Vector3d Move(const Pose2& delta, const Eigen::Vector3d& p) {
  const Eigen::Vector2d xy = delta * Eigen::Vector2d(p.x(), p.y());
  return {xy.x(), xy.y(), p.z()};
}

}  // namespace

std::vector<perception::WorldPlane> Apply(const PoseCorrection& correction,
                                          const std::vector<perception::WorldPlane>& planes) {
  std::vector<perception::WorldPlane> out = planes;
  if (!correction.valid) return out;
  const Eigen::Matrix2d R = Rotation2(correction.delta.yaw_rad);
  for (perception::WorldPlane& p : out) {
    p.plane.normal.head<2>() = R * p.plane.normal.head<2>();
    p.centroid_W = Move(correction.delta, p.centroid_W);
    p.plane.offset_m = -p.plane.normal.dot(p.centroid_W);
    for (auto& h : p.hull_W) h = Move(correction.delta, h);
  }
  return out;
}

PoseCorrection RegisterToMap(const PlaneMap& map, const std::vector<perception::WorldPlane>& view,
                             const Eigen::Vector2d& pivot_W, const RegistrationConfig& config) {
  PoseCorrection result;
  const double cos_normal = std::cos(config.normal_tolerance_rad);
  const double sin_upright = std::sin(config.upright_tolerance_rad);
  struct Match {
    const perception::WorldPlane* view;
    const perception::WorldPlane* map;
    double weight;
  };
  std::vector<Match> matches;
  for (const perception::WorldPlane& v : view) {
    if (std::abs(v.plane.normal.z()) > sin_upright) continue;
    const perception::WorldPlane* best = nullptr;
    double best_offset = config.offset_tolerance_m;
    for (const MapPlane& m : map.planes()) {
      const perception::WorldPlane& q = m.plane;
      if (std::abs(q.plane.normal.z()) > sin_upright || v.plane.normal.dot(q.plane.normal) < cos_normal) {
        continue;
      }
      const double offset = std::abs(q.plane.SignedDistance(v.centroid_W));
      if (offset < best_offset) best_offset = offset, best = &q;
    }
    if (best != nullptr) matches.push_back({&v, best, std::min(v.area_m2, best->area_m2)});
  }
  result.matches = static_cast<int>(matches.size());
  if (matches.empty()) return result;
  // The turn: area-weighted mean signed angle from the view's normals to the map's.
  double turn = 0.0, weights = 0.0;
  for (const Match& m : matches) {
    const Eigen::Vector2d a = m.view->plane.normal.head<2>().normalized();
    const Eigen::Vector2d b = m.map->plane.normal.head<2>().normalized();
    turn += m.weight * std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    weights += m.weight;
  }
  turn /= weights;
  // The shift, after turning about the pivot: n_m . (c' + t) + d_m = 0 for each match.
  const Eigen::Matrix2d R = Rotation2(turn);
  Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  for (const Match& m : matches) {
    const Eigen::Vector2d n = m.map->plane.normal.head<2>().normalized();
    const Eigen::Vector2d c = pivot_W + R * (m.view->centroid_W.head<2>() - pivot_W);
    // The map plane's 2-D line: n . x + d2 = 0 through its centroid.
    const double d2 = -n.dot(m.map->centroid_W.head<2>());
    A += m.weight * n * n.transpose();
    b += m.weight * n * (-(n.dot(c) + d2));
  }
  const double damping = 1e-3 * A.trace();
  const Eigen::Vector2d t = (A + damping * Eigen::Matrix2d::Identity()).ldlt().solve(b);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread(A);
  result.constrained_x = result.constrained_y = spread.eigenvalues()(0) > 0.05 * A.trace();
  if (!result.constrained_x) {  // one direction: say which axis it mostly is
    const Eigen::Vector2d fixed = spread.eigenvectors().col(1);
    result.constrained_x = std::abs(fixed.x()) > std::abs(fixed.y());
    result.constrained_y = !result.constrained_x;
  }
  if (std::abs(turn) > config.max_turn_rad || t.norm() > config.max_shift_m) return result;
  // delta = shift o turn about the pivot.
  result.delta.yaw_rad = turn;
  result.delta.position_m = pivot_W - R * pivot_W + t;
  result.valid = true;
  return result;
}

}  // namespace planegrip::mapping
