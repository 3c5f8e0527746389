#include "planegrip/perception/object_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "planegrip/core/polygon.hpp"

namespace planegrip::perception {

std::string to_string(ObjectStatus status) {
  switch (status) {
    case ObjectStatus::kNoFloor:
      return "no_floor";
    case ObjectStatus::kNoObject:
      return "no_object";
    case ObjectStatus::kNoFrontFace:
      return "no_front_face";
    case ObjectStatus::kOk:
      return "ok";
  }
  return "unknown";
}

std::vector<WorldPlane> PlanesInWorld(const PlaneDetection& detection,
                                      const Eigen::Isometry3d& X_WC) {
  std::vector<WorldPlane> planes;
  const Eigen::Vector3d image_right_W = X_WC.linear().col(0);  // the camera's X: right
  for (size_t i = 0; i < detection.planes.size(); ++i) {
    const DetectedPlane& p = detection.planes[i];
    WorldPlane w;
    w.plane.normal = X_WC.linear() * p.plane.normal;
    w.centroid_W = X_WC * p.centroid_m;
    w.plane.offset_m = -w.plane.normal.dot(w.centroid_W);
    const Eigen::Vector3d* hull = HullBegin(detection, p);
    for (int i = 0; i < p.hull_size; ++i) w.hull_W.push_back(X_WC * hull[i]);
    w.area_m2 = p.area_m2;
    w.pixels = p.pixels;
    // Which of the ends along the face runs towards the image's right side.
    const ImageSides sides = PlaneReachesImageSides(detection, static_cast<int>(i));
    const bool hi_is_right = AlongFace(w.plane.normal).dot(image_right_W.head<2>()) > 0.0;
    w.cut_hi = hi_is_right ? sides.right : sides.left;
    w.cut_lo = hi_is_right ? sides.left : sides.right;
    planes.push_back(std::move(w));
  }
  return planes;
}

Eigen::Vector2d AlongFace(const Eigen::Vector3d& normal) {
  const Eigen::Vector2d along(-normal.y(), normal.x());
  return along.norm() > 1e-9 ? along.normalized() : Eigen::Vector2d::UnitX();
}

Eigen::Vector2d ExtentAlong(const WorldPlane& plane, const Eigen::Vector2d& along) {
  Eigen::Vector2d extent(std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity());
  for (const auto& h : plane.hull_W) {
    const double s = along.dot(h.head<2>());
    extent = {std::min(extent.x(), s), std::max(extent.y(), s)};
  }
  return extent;
}

Eigen::Vector2d EndsAlong(const WorldPlane& plane, const Eigen::Vector2d& along) {
  if (!plane.has_ends) return ExtentAlong(plane, along);
  const double a = along.dot(plane.end_lo_W.head<2>()), b = along.dot(plane.end_hi_W.head<2>());
  return {std::min(a, b), std::max(a, b)};
}

namespace {

// Planes of one face, split by the detector: their normals within this (see MeasureFaceEnds).
constexpr double kPieceAngleRad = 10.0 * M_PI / 180.0;

}  // namespace

void MeasureFaceEnds(const PlaneDetection& detection, const sensor::OrganizedCloud& cloud,
                     const Eigen::Isometry3d& X_WC, const PlaneDetectorConfig& detector,
                     double min_height_m, std::vector<WorldPlane>* planes) {
  if (detection.labels.size() != cloud.size() || planes->size() != detection.planes.size() ||
      cloud.width <= 0) {
    return;
  }
  const double sin_upright = std::sin(20.0 * M_PI / 180.0);
  const size_t count = planes->size();
  std::vector<Eigen::Vector2d> along(count);
  std::vector<bool> upright(count);
  for (size_t k = 0; k < count; ++k) {
    along[k] = AlongFace((*planes)[k].plane.normal);
    upright[k] = std::abs((*planes)[k].plane.normal.z()) < sin_upright;
  }
  // The detector splits a noisy face into pieces, their normals a few degrees apart: plane
  // j is a piece of plane k's face when their normals are within kPieceAngle. A face's end
  // is followed over its pieces' pixels that lie on its plane, else it ends where a piece
  // begins (wide box, seed 2445673268, view G1: 28 mm short, and the pose corrected by it).
  const double cos_piece = std::cos(kPieceAngleRad);
  std::vector<std::vector<bool>> piece(count, std::vector<bool>(count, false));
  for (size_t k = 0; k < count; ++k) {
    for (size_t j = 0; j < count; ++j) {
      piece[k][j] =
          j != k && upright[k] && upright[j] &&
          detection.planes[k].plane.normal.dot(detection.planes[j].plane.normal) > cos_piece;
    }
  }
  // Per image row, each face's outermost pixels both ways; the face's end is the outer
  // quartile of the rows'. Not the extreme pixel: at a depth edge a pixel mixes the face's
  // depth with the background's, and one mixed little enough to stay on the plane lies along
  // its ray, outside the face. Nor the median row: in about half the rows the face's own last
  // pixel is the mixed one, off the plane and lost, and the median row ends a pixel short.
  // The outer quartile is a row whose last pixel survived. On the paper scene (trials, 100
  // runs, seed 1) the first view's width error from the labelled pixels: extremes +6.7 +- 1.1
  // mm, median -3.3 +- 3.6, outer quartile +0.1 +- 1.0; followed over the face's unlabelled
  // pixels, +0.3 +- 0.7 (the outline's extremes, before: +3.5 +- 5.7).
  constexpr double kOuterQuartile = 0.25;
  struct End {
    double s;
    Eigen::Vector3d p;
  };
  std::vector<std::vector<End>> lows(count), highs(count);
  std::vector<int> first(count), last(count);
  const int width = cloud.width;
  // A pixel on plane k's surface: valid, its own, unlabelled or a piece's, above the crease,
  // and within the detector's pixel distance of the plane (in the camera frame).
  const auto on_face = [&](int k, size_t i, Eigen::Vector3d* p_W) {
    const int label = detection.labels[i];
    if (!cloud.IsValid(i) || static_cast<size_t>(label) > count ||
        (label != 0 && label != k + 1 && !piece[k][label - 1])) {
      return false;
    }
    const Eigen::Vector3d p = cloud.Point(i).cast<double>();
    const Plane& plane = detection.planes[k].plane;
    if (std::abs(plane.SignedDistance(p)) >
        detector.pixel_distance_sigmas * detector.noise.Sigma(p.z())) {
      return false;
    }
    *p_W = X_WC * p;
    return p_W->z() >= min_height_m;
  };
  for (int v = 0; v < cloud.height; ++v) {
    std::fill(first.begin(), first.end(), -1);
    const size_t row = static_cast<size_t>(v) * width;
    Eigen::Vector3d p_W;
    for (int u = 0; u < width; ++u) {
      const int k = detection.labels[row + u] - 1;
      if (k < 0 || !upright[k] || !on_face(k, row + u, &p_W)) continue;
      if (first[k] < 0) first[k] = u;
      last[k] = u;
    }
    for (size_t k = 0; k < count; ++k) {
      if (first[k] < 0) continue;
      // From the row's outermost labelled pixels outwards while the depth stays on the
      // face: the detector leaves parts of a face unlabelled, and the face goes on there.
      int a = first[k], b = last[k];
      while (a > 0 && on_face(static_cast<int>(k), row + a - 1, &p_W)) --a;
      while (b + 1 < width && on_face(static_cast<int>(k), row + b + 1, &p_W)) ++b;
      on_face(static_cast<int>(k), row + a, &p_W);
      const End ea{along[k].dot(p_W.head<2>()), p_W};
      on_face(static_cast<int>(k), row + b, &p_W);
      const End eb{along[k].dot(p_W.head<2>()), p_W};
      lows[k].push_back(ea.s <= eb.s ? ea : eb);
      highs[k].push_back(ea.s <= eb.s ? eb : ea);
    }
  }
  const auto quantile = [](std::vector<End>& ends, double q) {
    auto mid = ends.begin() + static_cast<long>(q * (ends.size() - 1) + 0.5);
    std::nth_element(ends.begin(), mid, ends.end(),
                     [](const End& a, const End& b) { return a.s < b.s; });
    return mid->p;
  };
  for (size_t k = 0; k < count; ++k) {
    WorldPlane& w = (*planes)[k];
    w.has_ends = lows[k].size() >= 3;
    if (!w.has_ends) continue;
    const Eigen::Vector3d lo = quantile(lows[k], kOuterQuartile),
                          hi = quantile(highs[k], 1.0 - kOuterQuartile);
    w.end_lo_W = lo - w.plane.SignedDistance(lo) * w.plane.normal;
    w.end_hi_W = hi - w.plane.SignedDistance(hi) * w.plane.normal;
  }
}

double OutlineGap(const WorldPlane& a, const WorldPlane& b) {
  double gap = std::numeric_limits<double>::infinity();
  for (const auto& p : a.hull_W) {
    for (const auto& q : b.hull_W) gap = std::min(gap, (p - q).norm());
  }
  return gap;
}

ObjectEstimate EstimateObject(const std::vector<WorldPlane>& planes, const Pose2& X_WB,
                              const ObjectEstimatorConfig& config) {
  ObjectEstimate estimate;
  const double cos_level = std::cos(config.level_tolerance_rad);
  for (size_t i = 0; i < planes.size(); ++i) {
    const WorldPlane& p = planes[i];
    if (p.plane.normal.z() > cos_level &&
        std::abs(p.centroid_W.z()) < config.floor_height_tolerance_m &&
        (estimate.floor < 0 || p.area_m2 > planes[estimate.floor].area_m2)) {
      estimate.floor = static_cast<int>(i);
    }
  }
  if (estimate.floor < 0) return estimate;
  const double floor_z = planes[estimate.floor].centroid_W.z();
  estimate.bottom_z_m = floor_z;
  // Candidates: planes standing above the floor, big enough to be faces.
  std::vector<int> above;
  for (size_t i = 0; i < planes.size(); ++i) {
    const WorldPlane& p = planes[i];
    if (static_cast<int>(i) == estimate.floor || p.area_m2 < config.min_face_area_m2) continue;
    const double height = p.centroid_W.z() - floor_z;
    if (height > 0.005 && height < config.max_object_height_m) above.push_back(static_cast<int>(i));
  }
  if (above.empty()) {
    estimate.status = ObjectStatus::kNoObject;
    return estimate;
  }
  // The front face: upright, most facing the observer (normal against the line of sight).
  const double sin_vertical = std::sin(config.vertical_tolerance_rad);
  double best = 0.0;
  for (int i : above) {
    const WorldPlane& p = planes[i];
    if (std::abs(p.plane.normal.z()) > sin_vertical) continue;
    const Eigen::Vector2d sight = (p.centroid_W.head<2>() - X_WB.position_m).normalized();
    const double facing = -p.plane.normal.head<2>().normalized().dot(sight) * std::sqrt(p.area_m2);
    if (facing > best) best = facing, estimate.front = i;
  }
  if (estimate.front < 0) {
    estimate.status = ObjectStatus::kNoFrontFace;
    return estimate;
  }
  // The object: the faces reachable from the front face through small gaps.
  std::vector<bool> in(planes.size(), false);
  in[estimate.front] = true;
  for (bool grew = true; grew;) {
    grew = false;
    for (int i : above) {
      if (in[i]) continue;
      for (int j : above) {
        if (in[j] && OutlineGap(planes[i], planes[j]) < config.cluster_gap_m) {
          in[i] = true, grew = true;
          break;
        }
      }
    }
  }
  std::vector<Eigen::Vector2d> outline;
  estimate.top_z_m = floor_z;
  for (int i : above) {
    if (!in[i]) continue;
    estimate.faces.push_back(i);
    for (const auto& h : planes[i].hull_W) {
      outline.push_back(h.head<2>());
      estimate.top_z_m = std::max(estimate.top_z_m, h.z());
    }
  }
  ConvexHull(&outline, &estimate.footprint_W);
  // The object is convex and its upright faces' planes bound it: trim the outline (whose
  // extremes are edge pixels, the noisiest) to their half-planes, n.p <= n.c + 10 mm with n
  // the outward (sensor-facing) normal; the 10 mm keep a face's own outline, which lies on
  // its plane, from being cut by a degree of error in the normal. The top: the highest level
  // face, if one was seen.
  constexpr double kClipTolerance_m = 0.01;
  double level_top = -std::numeric_limits<double>::infinity();
  for (int i : estimate.faces) {
    const WorldPlane& p = planes[i];
    if (std::abs(p.plane.normal.z()) > std::cos(config.vertical_tolerance_rad)) {
      level_top = std::max(level_top, p.centroid_W.z());
      continue;
    }
    if (std::abs(p.plane.normal.z()) > sin_vertical) continue;
    const Eigen::Vector2d n = p.plane.normal.head<2>().normalized();
    const double limit = n.dot(p.centroid_W.head<2>()) + kClipTolerance_m;
    std::vector<Eigen::Vector2d> clipped = ClipToHalfPlane(estimate.footprint_W, n, limit);
    if (clipped.size() >= 3) estimate.footprint_W = std::move(clipped);
  }
  if (std::isfinite(level_top)) estimate.top_z_m = level_top;
  // l and r: the object's extremes across the line of sight from the observer, l on its
  // left (for a box seen square on, the front face's ends). Of points within 5 mm of an
  // extreme, the nearest to the observer (the front, not the top's far corner). From all
  // the faces' outline points, not the trimmed footprint's few corners: over 100 paper runs
  // the footprint's gave a width error of +1.6 +- 12.1 mm, the outline's +3.6 +- 5.8.
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : estimate.footprint_W) centre += p;
  centre /= std::max<double>(1.0, static_cast<double>(estimate.footprint_W.size()));
  const Eigen::Vector2d sight = (centre - X_WB.position_m).normalized();
  const Eigen::Vector2d across(-sight.y(), sight.x());  // to the observer's left
  // An upright face's ends where they were measured (MeasureFaceEnds: its pixels above the
  // floor crease) stand for its outline: along the crease floor pixels join the face, and its
  // outline reaches past the corners at the bottom.
  std::vector<Eigen::Vector2d> ends;
  for (int i : estimate.faces) {
    const WorldPlane& p = planes[i];
    if (p.has_ends && std::abs(p.plane.normal.z()) <= sin_vertical) {
      ends.push_back(p.end_lo_W.head<2>());
      ends.push_back(p.end_hi_W.head<2>());
    } else {
      for (const auto& h : p.hull_W) ends.push_back(h.head<2>());
    }
  }
  outline = std::move(ends);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : outline) {
    const double s = (p - X_WB.position_m).dot(across);
    lo = std::min(lo, s), hi = std::max(hi, s);
  }
  constexpr double kTie = 0.005;
  double l_near = std::numeric_limits<double>::infinity(), r_near = l_near;
  for (const auto& p : outline) {
    const Eigen::Vector2d d = p - X_WB.position_m;
    const double s = d.dot(across), ahead = d.dot(sight);
    if (s >= hi - kTie && ahead < l_near) l_near = ahead, estimate.l_W = p;
    if (s <= lo + kTie && ahead < r_near) r_near = ahead, estimate.r_W = p;
  }
  estimate.width_m = (estimate.l_W - estimate.r_W).norm();
  estimate.height_m = estimate.top_z_m - estimate.bottom_z_m;
  estimate.status = ObjectStatus::kOk;
  return estimate;
}

FootprintBound BoundFootprint(const std::vector<WorldPlane>& planes, const ObjectEstimate& estimate,
                              const std::vector<Eigen::Vector2d>& sensors_W,
                              const FootprintBoundConfig& config) {
  FootprintBound bound;
  bound.seen_W = estimate.footprint_W;
  if (bound.seen_W.empty()) return bound;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& p : bound.seen_W) centre += p;
  centre /= static_cast<double>(bound.seen_W.size());
  const double r = config.max_size_m;
  std::vector<Eigen::Vector2d> poly = {
      centre + Eigen::Vector2d(-r, -r), centre + Eigen::Vector2d(r, -r),
      centre + Eigen::Vector2d(r, r), centre + Eigen::Vector2d(-r, r)};
  // Each clip keeps n.p <= n.q + margin for a point q on the line; a clip that would leave
  // nothing (a face or view that contradicts the others) is not applied.
  const auto clip = [&](const Eigen::Vector2d& n, const Eigen::Vector2d& q, double margin) {
    std::vector<Eigen::Vector2d> clipped = ClipToHalfPlane(poly, n, n.dot(q) + margin);
    if (clipped.size() >= 3) poly = std::move(clipped);
  };
  const double sin_vertical = std::sin(20.0 * M_PI / 180.0);
  for (int i : estimate.faces) {
    const WorldPlane& p = planes[i];
    if (std::abs(p.plane.normal.z()) > sin_vertical) continue;
    clip(p.plane.normal.head<2>().normalized(), p.centroid_W.head<2>(), config.face_margin_m);
  }
  for (const Eigen::Vector2d& s : sensors_W) {
    const Eigen::Vector2d sight = centre - s;
    if (sight.norm() < 1e-6) continue;
    // The outline's extremes by their angle off the line of sight: the silhouette.
    double left = -INFINITY, right = INFINITY;
    Eigen::Vector2d at_left = centre, at_right = centre;
    for (const auto& p : bound.seen_W) {
      const Eigen::Vector2d d = p - s;
      const double angle = std::atan2(sight.x() * d.y() - sight.y() * d.x(), sight.dot(d));
      if (angle > left) left = angle, at_left = p;
      if (angle < right) right = angle, at_right = p;
    }
    const Eigen::Vector2d dl = (at_left - s).normalized(), dr = (at_right - s).normalized();
    // Nothing left of the left line, nor right of the right one.
    clip(Eigen::Vector2d(-dl.y(), dl.x()), s, config.silhouette_margin_m);
    clip(Eigen::Vector2d(dr.y(), -dr.x()), s, config.silhouette_margin_m);
  }
  // Closed: the square's corners were all cut away.
  bound.closed = true;
  for (const auto& p : poly) {
    if ((p - centre).cwiseAbs().maxCoeff() > r - 1e-9) bound.closed = false;
  }
  // Every seen point inside (the margins keep them; a contradicting clip was skipped).
  std::vector<Eigen::Vector2d> points = poly;
  points.insert(points.end(), bound.seen_W.begin(), bound.seen_W.end());
  ConvexHull(&points, &bound.bound_W, 1e-6);
  bound.unseen_area_m2 =
      std::max(0.0, PolygonArea(bound.bound_W) - std::abs(PolygonArea(bound.seen_W)));
  return bound;
}

}  // namespace planegrip::perception
