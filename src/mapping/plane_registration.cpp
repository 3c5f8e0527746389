#include "planegrip/mapping/plane_registration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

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
    p.end_lo_W = Move(correction.delta, p.end_lo_W);
    p.end_hi_W = Move(correction.delta, p.end_hi_W);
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
      if (std::abs(q.plane.normal.z()) > sin_upright ||
          v.plane.normal.dot(q.plane.normal) < cos_normal) {
        continue;
      }
      const double offset = std::abs(q.plane.SignedDistance(v.centroid_W));
      if (offset < best_offset) best_offset = offset, best = &q;
    }
    if (best != nullptr) matches.push_back({&v, best, std::min(v.area_m2, best->area_m2)});
  }
  result.matches = static_cast<int>(matches.size());
  if (matches.empty()) {
    result.refusal = "no upright face of the view matches the map's";
    return result;
  }
  // The turn: area-weighted mean signed angle from the view's normals to the map's; its
  // deviation that of one normal over the matches' effective number.
  double turn = 0.0, weights = 0.0, weights2 = 0.0;
  for (const Match& m : matches) {
    const Eigen::Vector2d a = m.view->plane.normal.head<2>().normalized();
    const Eigen::Vector2d b = m.map->plane.normal.head<2>().normalized();
    turn += m.weight * std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    weights += m.weight;
    weights2 += m.weight * m.weight;
  }
  turn /= weights;
  result.turn_std_rad = config.normal_sigma_rad / std::sqrt(weights * weights / weights2);
  // The shift t after turning about the pivot, from measurements a . t = r of deviation sigma:
  // a face's offset (a its normal) and a face's edge (a along the face).
  const Eigen::Matrix2d R = Rotation2(turn);
  const auto turned = [&](const Eigen::Vector3d& p) -> Eigen::Vector2d {
    return pivot_W + R * (p.head<2>() - pivot_W);
  };
  struct Measure {
    Eigen::Vector2d a;
    double r, sigma;
    int edge_match;  ///< its index in result.edge_matches, or -1: a face's offset
  };
  std::vector<Measure> measures;
  for (const Match& m : matches) {
    const Eigen::Vector2d n = m.map->plane.normal.head<2>().normalized();
    measures.push_back({n, n.dot(m.map->centroid_W.head<2>() - turned(m.view->centroid_W)),
                        config.plane_sigma_m, -1});
    const Eigen::Vector2d along = perception::AlongFace(m.map->plane.normal);
    const Eigen::Vector2d in_map = perception::EndsAlong(*m.map, along);
    Eigen::Vector2d in_view(std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity());
    if (m.view->has_ends) {
      for (const auto* end : {&m.view->end_lo_W, &m.view->end_hi_W}) {
        const double s = along.dot(turned(*end));
        in_view = {std::min(in_view.x(), s), std::max(in_view.y(), s)};
      }
    } else {
      for (const auto& h : m.view->hull_W) {
        const double s = along.dot(turned(h));
        in_view = {std::min(in_view.x(), s), std::max(in_view.y(), s)};
      }
    }
    // Each end that both saw as an edge, close enough to be the same edge: within
    // edge_tolerance_m alone, within max_shift_m when the other end agrees (the face's width
    // the same within the ends' noise). When both ends are edges but disagree, one of them is
    // no edge: the one within edge_tolerance_m is used when the other is not (odometry's
    // error is more likely small than large), else neither. Each is recorded, used or not.
    const double r_lo = in_map.x() - in_view.x(), r_hi = in_map.y() - in_view.y();
    // A small plane is a piece of a face (the detector splits a noisy one): its ends are
    // where it was split, no edges.
    const bool whole = std::min(m.view->area_m2, m.map->area_m2) >= config.min_edge_face_area_m2;
    const bool lo =
        whole && !m.view->cut_lo && !m.map->cut_lo && std::abs(r_lo) < config.max_shift_m;
    const bool hi =
        whole && !m.view->cut_hi && !m.map->cut_hi && std::abs(r_hi) < config.max_shift_m;
    const int plane = static_cast<int>(m.view - view.data());
    const auto record = [&](bool high, double r) {
      result.edge_matches.push_back({plane, high, r, false});
      return static_cast<int>(result.edge_matches.size()) - 1;
    };
    const int k_lo = lo ? record(false, r_lo) : -1, k_hi = hi ? record(true, r_hi) : -1;
    const auto use = [&](int k) {
      measures.push_back({along, result.edge_matches[k].residual_m, config.edge_sigma_m, k});
    };
    const double tolerance = config.edge_tolerance_m;
    if (lo && hi && std::abs(r_lo - r_hi) <= 4.0 * std::sqrt(2.0) * config.edge_sigma_m) {
      use(k_lo);
      use(k_hi);
    } else if (lo && hi && (std::abs(r_lo) < tolerance) == (std::abs(r_hi) < tolerance)) {
      continue;  // they disagree, and both or neither is near: nothing says which is the edge
    } else if (lo && std::abs(r_lo) < tolerance) {
      use(k_lo);
    } else if (hi && std::abs(r_hi) < tolerance) {
      use(k_hi);
    }
  }
  // Weighted least squares in the directions the measurements fix; a measurement more than
  // four sigmas off the solution (a wrong edge, a misplaced face) is dropped, and it is solved
  // again, a few times at most.
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  for (int pass = 0; pass < 4; ++pass) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (const Measure& m : measures) {
      const double w = 1.0 / (m.sigma * m.sigma);
      A += w * m.a * m.a.transpose();
      b += w * m.r * m.a;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> info(A);
    t.setZero();
    result.shift_covariance.setZero();
    result.refused_along.setZero();
    result.fixed_directions = 0;
    for (int i = 0; i < 2; ++i) {
      const double lambda = info.eigenvalues()(i);
      const Eigen::Vector2d v = info.eigenvectors().col(i);
      if (lambda * config.max_std_m * config.max_std_m < 1.0) {
        result.refused_along = v;
        continue;
      }
      t += v * v.dot(b) / lambda;
      result.shift_covariance += v * v.transpose() / lambda;
      ++result.fixed_directions;
    }
    size_t worst = measures.size();
    double worst_ratio = 4.0;
    for (size_t k = 0; k < measures.size(); ++k) {
      const double ratio = std::abs(measures[k].a.dot(t) - measures[k].r) / measures[k].sigma;
      if (ratio > worst_ratio) worst_ratio = ratio, worst = k;
    }
    if (worst == measures.size()) break;
    measures.erase(measures.begin() + static_cast<long>(worst));
  }
  for (const Measure& m : measures) {
    if (m.edge_match >= 0) result.edge_matches[m.edge_match].used = true, ++result.edges;
  }
  if (result.fixed_directions == 0) {
    result.refusal = "the matched faces fix no direction of the shift";
    return result;
  }
  if (std::abs(turn) > config.max_turn_rad) {
    result.refusal = "the turn is larger than max_turn";
    return result;
  }
  if (t.norm() > config.max_shift_m) {
    result.refusal = "the shift is larger than max_shift";
    return result;
  }
  // delta = shift o turn about the pivot.
  result.delta.yaw_rad = turn;
  result.delta.position_m = pivot_W - R * pivot_W + t;
  result.valid = true;
  return result;
}

}  // namespace planegrip::mapping
