#include "planegrip/mapping/plane_map.hpp"

#include <gtest/gtest.h>

namespace planegrip::mapping {
namespace {

// A rectangle of the plane x = x0 (normal -X), spanning y0..y1 and z 0..0.15.
perception::WorldPlane Face(double x0, double y0, double y1, int pixels = 1000) {
  perception::WorldPlane p;
  p.plane.normal = Eigen::Vector3d(-1, 0, 0);
  p.plane.offset_m = x0;
  p.centroid_W = Eigen::Vector3d(x0, 0.5 * (y0 + y1), 0.075);
  p.hull_W = {{x0, y0, 0}, {x0, y1, 0}, {x0, y1, 0.15}, {x0, y0, 0.15}};
  p.area_m2 = (y1 - y0) * 0.15;
  p.pixels = pixels;
  return p;
}

TEST(PlaneMap, TheSameFaceFromTwoViewsBecomesOnePlane) {
  PlaneMap dut;
  dut.Add({Face(0.470, -0.135, 0.05)}, 0);
  const std::vector<int> joined = dut.Add({Face(0.472, -0.05, 0.135)}, 1);  // 2 mm off
  ASSERT_EQ(dut.planes().size(), 1u);
  EXPECT_EQ(joined[0], 0);
  const MapPlane& fused = dut.planes()[0];
  EXPECT_EQ(fused.views, (std::vector<int>{0, 1}));
  EXPECT_NEAR(fused.plane.plane.SignedDistance(Eigen::Vector3d(0.471, 0, 0)), 0.0, 0.001);
  // The outline covers both: 270 mm wide.
  double lo = 1e9, hi = -1e9;
  for (const auto& h : fused.plane.hull_W) lo = std::min(lo, h.y()), hi = std::max(hi, h.y());
  EXPECT_NEAR(hi - lo, 0.270, 1e-6);
  EXPECT_NEAR(fused.plane.area_m2, 0.270 * 0.15, 1e-6);
  EXPECT_EQ(fused.plane.pixels, 2000);
}

TEST(PlaneMap, ParallelOffsetFacesAndDistantCoplanarOnesStayApart) {
  PlaneMap dut;
  dut.Add({Face(0.470, -0.135, 0.135)}, 0);
  dut.Add({Face(0.520, -0.135, 0.135)}, 1);  // 5 cm behind: another face
  dut.Add({Face(0.470, 0.50, 0.70)}, 2);     // same plane, 36 cm away: another object
  EXPECT_EQ(dut.planes().size(), 3u);
  perception::WorldPlane top = Face(0.470, -0.1, 0.1);
  top.plane.normal = Eigen::Vector3d::UnitZ();  // not parallel at all
  dut.Add({top}, 3);
  EXPECT_EQ(dut.planes().size(), 4u);
}

// Each of the three rules at its edge, 10 % inside and 10 % outside: a tolerance 10 % wider
// or narrower than the configured one fails here.
TEST(PlaneMap, JoinsFacesOnlyWithinEachTolerance) {
  const PlaneMapConfig config;
  const auto joined = [&](const perception::WorldPlane& second) {
    PlaneMap dut(config);
    dut.Add({Face(0.470, -0.135, 0.05)}, 0);
    dut.Add({second}, 1);
    return dut.planes().size() == 1u;
  };
  for (double k : {0.9, 1.1}) {
    SCOPED_TRACE(k);
    const bool inside = k < 1.0;
    // Offset: the second face behind the first by k times the tolerance.
    EXPECT_EQ(joined(Face(0.470 + k * config.offset_tolerance_m, -0.05, 0.135)), inside);
    // Outline: coplanar, starting k times the gap beyond the first's edge.
    EXPECT_EQ(joined(Face(0.470, 0.05 + k * config.outline_gap_m, 0.2)), inside);
    // Angle: turned about its centroid's vertical by k times the tolerance.
    perception::WorldPlane turned = Face(0.470, 0.0, 0.1);
    const double a = k * config.normal_tolerance_rad;
    turned.plane.normal = Eigen::Vector3d(-std::cos(a), std::sin(a), 0.0);
    turned.plane.offset_m = -turned.plane.normal.dot(turned.centroid_W);
    for (Eigen::Vector3d& h : turned.hull_W) {  // the outline turned with it
      const Eigen::Vector3d r = h - turned.centroid_W;
      h = turned.centroid_W + Eigen::Vector3d(r.y() * std::sin(a), r.y() * std::cos(a), r.z());
    }
    EXPECT_EQ(joined(turned), inside);
  }
}

}  // namespace
}  // namespace planegrip::mapping
