#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include <random>

#include "planegrip/core/polygon.hpp"

namespace planegrip {
namespace {

TEST(ConvexHull, KeepsTheCornersOfASquareAndDropsInteriorAndEdgePoints) {
  std::vector<Eigen::Vector2d> points = {{0, 0},     {1, 0},   {1, 1},     {0, 1},
                                         {0.5, 0.5}, {0.5, 0}, {0.2, 0.7}, {1, 1}};
  std::vector<Eigen::Vector2d> dut;
  ConvexHull(&points, &dut);
  ASSERT_EQ(dut.size(), 4u);
  EXPECT_NEAR(PolygonArea(dut), 1.0, 1e-12);  // counter-clockwise: positive
}

TEST(PolygonArea, IsSignedByTheWindingAndIndependentOfWhereThePolygonLies) {
  // A right triangle of legs 2 and 1 away from the origin (a unit square at the origin
  // would give 1 even with a wrong cross product), and an L-shaped hexagon.
  const std::vector<Eigen::Vector2d> triangle = {{1, 1}, {3, 1}, {1, 2}};
  EXPECT_NEAR(PolygonArea(triangle), 1.0, 1e-12);
  const std::vector<Eigen::Vector2d> clockwise(triangle.rbegin(), triangle.rend());
  EXPECT_NEAR(PolygonArea(clockwise), -1.0, 1e-12);
  const std::vector<Eigen::Vector2d> ell = {{5, 5}, {8, 5}, {8, 6}, {6, 6}, {6, 9}, {5, 9}};
  EXPECT_NEAR(PolygonArea(ell), 3.0 + 3.0, 1e-12);  // 3 x 1 foot and 1 x 3 upright
}

TEST(ConvexHull, HandlesDegenerateInput) {
  std::vector<Eigen::Vector2d> none, hull;
  ConvexHull(&none, &hull);
  EXPECT_TRUE(hull.empty());
  std::vector<Eigen::Vector2d> same = {{1, 2}, {1, 2}, {1, 2}};
  ConvexHull(&same, &hull);
  EXPECT_EQ(hull.size(), 1u);
}

TEST(MinAreaRectangle, FindsARotatedRectangle) {
  const double angle = 0.4;
  const Eigen::Vector2d u(std::cos(angle), std::sin(angle)), v(-u.y(), u.x());
  const Eigen::Vector2d center(3.0, -1.0);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> a(-1.0, 1.0);
  std::vector<Eigen::Vector2d> points;
  for (double su : {-1.0, 1.0}) {
    for (double sv : {-1.0, 1.0}) points.push_back(center + su * 0.30 * u + sv * 0.10 * v);
  }
  for (int i = 0; i < 200; ++i) points.push_back(center + a(rng) * 0.30 * u + a(rng) * 0.10 * v);
  std::vector<Eigen::Vector2d> hull;
  ConvexHull(&points, &hull);
  const Rectangle2 dut = MinAreaRectangle(hull);
  EXPECT_NEAR(dut.size.x(), 0.60, 1e-9);
  EXPECT_NEAR(dut.size.y(), 0.20, 1e-9);
  EXPECT_NEAR(std::abs(dut.axis.dot(u)), 1.0, 1e-9);
  EXPECT_TRUE(dut.center.isApprox(center, 1e-9));
}

TEST(MinAreaRectangle, EmptyAndSinglePointGiveZeroSize) {
  EXPECT_EQ(MinAreaRectangle({}).size, Eigen::Vector2d::Zero());
  const Rectangle2 one = MinAreaRectangle({{2, 3}});
  EXPECT_EQ(one.center, Eigen::Vector2d(2, 3));
  EXPECT_EQ(one.size, Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace planegrip

namespace planegrip {
namespace {

TEST(ConvexHullOfSorted, EqualsConvexHullOnSortedInput) {
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> coordinate(0, 40);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Eigen::Vector2d> points;
    for (int i = 0; i < 60; ++i) points.emplace_back(coordinate(rng), coordinate(rng));
    std::vector<Eigen::Vector2d> expected, dut;
    ConvexHull(&points, &expected);  // sorts and deduplicates `points`
    ConvexHullOfSorted(points, &dut);
    ASSERT_EQ(dut.size(), expected.size());
    for (size_t i = 0; i < dut.size(); ++i) EXPECT_EQ(dut[i], expected[i]);
  }
}

TEST(ClipToHalfPlane, KeepsThePartBehindTheLineAndNothingOfAPolygonBeyondIt) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  // x <= 0.25: a quarter of it, its corners on the line.
  const auto left = ClipToHalfPlane(square, {1, 0}, 0.25);
  EXPECT_NEAR(PolygonArea(left), 0.25, 1e-12);
  for (const auto& p : left) EXPECT_LE(p.x(), 0.25 + 1e-12);
  // A diagonal cut keeps a triangle: x + y <= 1.
  EXPECT_NEAR(PolygonArea(ClipToHalfPlane(square, {1, 1}, 1.0)), 0.5, 1e-12);
  EXPECT_TRUE(ClipToHalfPlane(square, {1, 0}, -0.1).empty());
  EXPECT_EQ(ClipToHalfPlane(square, {1, 0}, 2.0).size(), 4u);
}

TEST(DistanceToPolygon, IsZeroInsideAndTheNearestEdgeOutside) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  EXPECT_EQ(DistanceToPolygon(square, {0.5, 0.5}), 0.0);
  EXPECT_NEAR(DistanceToPolygon(square, {1.5, 0.5}), 0.5, 1e-12);         // beyond an edge
  EXPECT_NEAR(DistanceToPolygon(square, {2, 2}), std::sqrt(2.0), 1e-12);  // beyond a corner
  EXPECT_TRUE(std::isinf(DistanceToPolygon({}, {0, 0})));
}

}  // namespace
}  // namespace planegrip

namespace planegrip {
namespace {

TEST(PolygonCentroid, IsTheAreasCentreInEitherOrientationAndTheMeanWithoutArea) {
  // An L of two unit squares and one more below the left: its area's centre, not its
  // vertices' mean (which the corner's extra points pull).
  std::vector<Eigen::Vector2d> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const Eigen::Vector2d expected(5.0 / 6.0, 5.0 / 6.0);
  EXPECT_LT((PolygonCentroid(l) - expected).norm(), 1e-12);
  std::reverse(l.begin(), l.end());
  EXPECT_LT((PolygonCentroid(l) - expected).norm(), 1e-12);
  // Far from the origin, as a footprint in W is not.
  for (auto& p : l) p += Eigen::Vector2d(1e5, -2e5);
  EXPECT_LT((PolygonCentroid(l) - (expected + Eigen::Vector2d(1e5, -2e5))).norm(), 1e-6);
  EXPECT_LT((PolygonCentroid({{0, 0}, {2, 2}}) - Eigen::Vector2d(1, 1)).norm(), 1e-12);
  EXPECT_EQ(PolygonCentroid({}), Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace planegrip
