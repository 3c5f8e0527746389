#include "planegrip/mapping/plane_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planegrip/core/polygon.hpp"

namespace planegrip::mapping {
namespace {

// Whether the outlines of a and b touch (within `gap`), or one lies over the other (a
// centroid within the other's extent).
bool Near(const perception::WorldPlane& a, const perception::WorldPlane& b, double gap) {
  if (perception::OutlineGap(a, b) <= gap) return true;
  const auto within = [](const perception::WorldPlane& outer, const perception::WorldPlane& inner) {
    double reach = 0.0;
    for (const auto& h : outer.hull_W) reach = std::max(reach, (h - outer.centroid_W).norm());
    return (inner.centroid_W - outer.centroid_W).norm() < reach;
  };
  return within(a, b) || within(b, a);
}

// a and b fused: area-weighted plane, pixel-weighted centroid, outline the hull of both.
perception::WorldPlane Fuse(const perception::WorldPlane& a, const perception::WorldPlane& b) {
  perception::WorldPlane f;
  const double wa = std::max(a.area_m2, 1e-9), wb = std::max(b.area_m2, 1e-9);
  Eigen::Vector3d nb = b.plane.normal;
  if (nb.dot(a.plane.normal) < 0.0) nb = -nb;
  f.plane.normal = (wa * a.plane.normal + wb * nb).normalized();
  const double pa = std::max(a.pixels, 1), pb = std::max(b.pixels, 1);
  f.centroid_W = (pa * a.centroid_W + pb * b.centroid_W) / (pa + pb);
  f.plane.offset_m = -f.plane.normal.dot(f.centroid_W);
  f.pixels = a.pixels + b.pixels;
  // The outline, in the fused plane's coordinates.
  const Eigen::Vector3d u = f.plane.normal.unitOrthogonal(), v = f.plane.normal.cross(u);
  std::vector<Eigen::Vector2d> points, hull;
  for (const auto* plane : {&a, &b}) {
    for (const auto& h : plane->hull_W) {
      const Eigen::Vector3d d = h - f.centroid_W;
      points.emplace_back(d.dot(u), d.dot(v));
    }
  }
  ConvexHull(&points, &hull, 1e-4);
  for (const auto& h : hull) f.hull_W.push_back(f.centroid_W + h.x() * u + h.y() * v);
  f.area_m2 = hull.size() >= 3 ? std::abs(PolygonArea(hull)) : std::max(a.area_m2, b.area_m2);
  // Each end along the face: the farther-reaching plane's, cut or not; where both end
  // together (within 5 mm), an edge when either saw one. The measured ends likewise.
  const Eigen::Vector2d along = perception::AlongFace(f.plane.normal);
  const Eigen::Vector2d ea = perception::EndsAlong(a, along), eb = perception::EndsAlong(b, along);
  const bool flipped = b.plane.normal.dot(a.plane.normal) < 0.0;
  const bool b_cut_lo = flipped ? b.cut_hi : b.cut_lo, b_cut_hi = flipped ? b.cut_lo : b.cut_hi;
  constexpr double kSameEnd = 0.005;
  f.cut_lo = ea.x() < eb.x() - kSameEnd   ? a.cut_lo
             : eb.x() < ea.x() - kSameEnd ? b_cut_lo
                                          : a.cut_lo && b_cut_lo;
  f.cut_hi = ea.y() > eb.y() + kSameEnd   ? a.cut_hi
             : eb.y() > ea.y() + kSameEnd ? b_cut_hi
                                          : a.cut_hi && b_cut_hi;
  if (a.has_ends && b.has_ends) {
    const auto end_at = [&](const perception::WorldPlane& p, bool low) {
      const Eigen::Vector3d& e1 = p.end_lo_W;
      const Eigen::Vector3d& e2 = p.end_hi_W;
      const bool first = (along.dot(e1.head<2>()) < along.dot(e2.head<2>())) == low;
      return first ? e1 : e2;
    };
    f.has_ends = true;
    f.end_lo_W = ea.x() <= eb.x() ? end_at(a, true) : end_at(b, true);
    f.end_hi_W = ea.y() >= eb.y() ? end_at(a, false) : end_at(b, false);
  }
  return f;
}

}  // namespace

PlaneMap::PlaneMap(const PlaneMapConfig& config) : config_(config) {}

std::vector<int> PlaneMap::Add(const std::vector<perception::WorldPlane>& planes, int view) {
  std::vector<int> joined;
  const double cos_tolerance = std::cos(config_.normal_tolerance_rad);
  for (const perception::WorldPlane& p : planes) {
    int match = -1;
    for (size_t m = 0; m < planes_.size(); ++m) {
      const perception::WorldPlane& q = planes_[m].plane;
      if (p.plane.normal.dot(q.plane.normal) < cos_tolerance) continue;
      // Each centroid on the other's plane, and the outlines touching or overlapping.
      if (std::abs(q.plane.SignedDistance(p.centroid_W)) > config_.offset_tolerance_m ||
          std::abs(p.plane.SignedDistance(q.centroid_W)) > config_.offset_tolerance_m) {
        continue;
      }
      if (!Near(p, q, config_.outline_gap_m)) continue;
      match = static_cast<int>(m);
      break;
    }
    if (match < 0) {
      planes_.push_back({p, {view}});
      joined.push_back(static_cast<int>(planes_.size()) - 1);
      continue;
    }
    planes_[match].plane = Fuse(planes_[match].plane, p);
    if (std::find(planes_[match].views.begin(), planes_[match].views.end(), view) ==
        planes_[match].views.end()) {
      planes_[match].views.push_back(view);
    }
    joined.push_back(match);
  }
  return joined;
}

std::vector<perception::WorldPlane> PlaneMap::WorldPlanes() const {
  std::vector<perception::WorldPlane> out;
  for (const MapPlane& m : planes_) out.push_back(m.plane);
  return out;
}

}  // namespace planegrip::mapping
