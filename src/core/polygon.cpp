#include "planegrip/core/polygon.hpp"

#include <algorithm>
#include <limits>

namespace planegrip {
namespace {

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

}  // namespace

void ConvexHull(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull,
                double tolerance) {
  std::vector<Eigen::Vector2d>& p = *points;
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  ConvexHullOfSorted(p, hull, tolerance);
}

void ConvexHullOfSorted(const std::vector<Eigen::Vector2d>& p, std::vector<Eigen::Vector2d>* hull,
                        double tolerance) {
  hull->clear();
  const size_t n = p.size();
  if (n < 3) {
    hull->assign(p.begin(), p.end());
    return;
  }
  hull->resize(2 * n);
  std::vector<Eigen::Vector2d>& h = *hull;
  // Cross(o, a, b) is |b - o| times the distance of a from the line o-b: pop a when it is
  // not at least `tolerance` outside that chord.
  const auto pop = [&h, tolerance](size_t k, const Eigen::Vector2d& next) {
    return Cross(h[k - 2], h[k - 1], next) <= tolerance * (next - h[k - 2]).norm();
  };
  size_t k = 0;
  for (size_t i = 0; i < n; ++i) {  // lower hull
    while (k >= 2 && pop(k, p[i])) --k;
    h[k++] = p[i];
  }
  for (size_t i = n - 1, lower = k + 1; i > 0; --i) {  // upper hull
    while (k >= lower && pop(k, p[i - 1])) --k;
    h[k++] = p[i - 1];
  }
  hull->resize(k - 1);  // the last point repeats the first
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
  double twice_area = 0.0;
  for (size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % n];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice_area;
}

Eigen::Vector2d PolygonCentroid(const std::vector<Eigen::Vector2d>& polygon) {
  if (polygon.empty()) return Eigen::Vector2d::Zero();
  // About the first vertex, for precision far from the origin.
  const Eigen::Vector2d o = polygon[0];
  double twice_area = 0.0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Eigen::Vector2d a = polygon[i] - o, b = polygon[(i + 1) % n] - o;
    const double cross = a.x() * b.y() - b.x() * a.y();
    twice_area += cross;
    weighted += cross * (a + b);
    mean += polygon[i];
  }
  if (std::abs(twice_area) < 1e-12) return mean / static_cast<double>(polygon.size());
  return o + weighted / (3.0 * twice_area);
}

std::vector<Eigen::Vector2d> ClipToHalfPlane(const std::vector<Eigen::Vector2d>& poly,
                                             const Eigen::Vector2d& n, double limit) {
  std::vector<Eigen::Vector2d> clipped;
  for (size_t k = 0, m = poly.size(); k < m; ++k) {
    const Eigen::Vector2d& a = poly[k];
    const Eigen::Vector2d& b = poly[(k + 1) % m];
    const double da = n.dot(a) - limit, db = n.dot(b) - limit;
    if (da <= 0.0) clipped.push_back(a);
    if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
      clipped.push_back(a + (b - a) * (da / (da - db)));
    }
  }
  return clipped;
}

double DistanceToPolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  if (poly.empty()) return std::numeric_limits<double>::infinity();
  bool inside = poly.size() >= 3;
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0, m = poly.size(); k < m; ++k) {
    const Eigen::Vector2d& a = poly[k];
    const Eigen::Vector2d& b = poly[(k + 1) % m];
    const Eigen::Vector2d ab = b - a;
    const double t =
        ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * ab - p).norm());
    if (ab.x() * (p - a).y() - ab.y() * (p - a).x() < 0.0) inside = false;  // right of an edge
  }
  return inside ? 0.0 : best;
}

Rectangle2 MinAreaRectangle(const std::vector<Eigen::Vector2d>& convex_polygon) {
  Rectangle2 best;
  const size_t n = convex_polygon.size();
  if (n == 0) return best;
  if (n == 1) {
    best.center = convex_polygon[0];
    return best;
  }
  double best_area = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d edge = convex_polygon[(i + 1) % n] - convex_polygon[i];
    if (edge.norm() <= 0.0) continue;
    const Eigen::Vector2d u = edge.normalized();
    const Eigen::Vector2d v(-u.y(), u.x());
    double min_u = std::numeric_limits<double>::infinity(), max_u = -min_u;
    double min_v = min_u, max_v = -min_u;
    for (const Eigen::Vector2d& p : convex_polygon) {
      const double pu = p.dot(u), pv = p.dot(v);
      min_u = std::min(min_u, pu), max_u = std::max(max_u, pu);
      min_v = std::min(min_v, pv), max_v = std::max(max_v, pv);
    }
    const double area = (max_u - min_u) * (max_v - min_v);
    if (area < best_area) {
      best_area = area;
      best.center = u * (0.5 * (min_u + max_u)) + v * (0.5 * (min_v + max_v));
      const double su = max_u - min_u, sv = max_v - min_v;
      best.axis = su >= sv ? u : v;
      best.size = Eigen::Vector2d(std::max(su, sv), std::min(su, sv));
    }
  }
  return best;
}

}  // namespace planegrip
