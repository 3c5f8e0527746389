#pragma once

#include <Eigen/Core>
#include <vector>

namespace planegrip {

/// Convex hull of 2-D points by Andrew's monotone chain, counter-clockwise, no repeated
/// vertices; a vertex within `tolerance` (same unit as the points) of the chord between its
/// neighbours is dropped, so noisy straight edges give no spurious vertices. Fewer than three
/// distinct points give those points. Writes into `hull` (reusing its storage) and sorts
/// `points` in place.
void ConvexHull(std::vector<Eigen::Vector2d>* points, std::vector<Eigen::Vector2d>* hull,
                double tolerance = 0.0);

/// ConvexHull of points already sorted by x, then y, without repeats (for instance the row
/// extremes of an image region, as (row, column)); `points` is left as it is.
void ConvexHullOfSorted(const std::vector<Eigen::Vector2d>& points,
                        std::vector<Eigen::Vector2d>* hull, double tolerance = 0.0);

/// Area of a simple polygon (positive when counter-clockwise).
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

/// The centroid of a simple polygon's area (either orientation); for one of no area (a line,
/// a point) the mean of its vertices; the origin for none.
Eigen::Vector2d PolygonCentroid(const std::vector<Eigen::Vector2d>& polygon);

/// The part of a convex polygon where n.p <= limit (Sutherland-Hodgman against one line; the
/// order of the vertices kept). Empty when none of it is.
std::vector<Eigen::Vector2d> ClipToHalfPlane(const std::vector<Eigen::Vector2d>& convex_polygon,
                                             const Eigen::Vector2d& n, double limit);

/// Distance from p to a convex polygon (counter-clockwise); 0 inside it, infinity for none.
double DistanceToPolygon(const std::vector<Eigen::Vector2d>& convex_polygon,
                         const Eigen::Vector2d& p);

/// A rectangle in the plane: centre, unit direction of its first side, and side lengths.
struct Rectangle2 {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d axis = Eigen::Vector2d::UnitX();  ///< direction of `size.x()`
  Eigen::Vector2d size = Eigen::Vector2d::Zero();   ///< side lengths, size.x() >= size.y()
};

/// Minimum-area enclosing rectangle of a convex polygon (rotating calipers: one side of the
/// optimum lies on a hull edge). An empty polygon gives a zero rectangle at the origin.
Rectangle2 MinAreaRectangle(const std::vector<Eigen::Vector2d>& convex_polygon);

}  // namespace planegrip
