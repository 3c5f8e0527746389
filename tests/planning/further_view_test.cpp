#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"
#include "planegrip/planning/observation_planner.hpp"

namespace planegrip::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

// An upright face of the paper box (x in [0.47, 0.675], y in [-0.135, 0.135], 0.15 m high)
// by its outward normal.
FaceOutline BoxFace(const Eigen::Vector2d& n) {
  const Eigen::Vector2d c(0.5725, 0.0), half(0.1025, 0.135);
  const Eigen::Vector2d along(-n.y(), n.x());
  const Eigen::Vector2d mid = c + Eigen::Vector2d(n.x() * half.x(), n.y() * half.y());
  const double extent = std::abs(along.x()) * half.x() + std::abs(along.y()) * half.y();
  FaceOutline f;
  f.normal_W = {n.x(), n.y(), 0.0};
  for (double s : {-extent, extent}) {
    for (double z : {0.0, 0.15}) {
      const Eigen::Vector2d p = mid + s * along;
      f.hull_W.emplace_back(p.x(), p.y(), z);
    }
  }
  f.area_m2 = 2 * extent * 0.15;
  return f;
}

// The footprint's bound: the box, with 25 mm more behind and to the left (unseen).
const std::vector<Eigen::Vector2d> kBound = {
    {0.47, -0.135}, {0.70, -0.135}, {0.70, 0.16}, {0.47, 0.16}};

ObservationPlannerConfig Sensor() {
  ObservationPlannerConfig c;  // the paper's mount: 0.163 m up, 0.170 m ahead, 10 deg down
  c.half_horizontal_fov_rad = 30.0 * kDeg;
  return c;
}

const Pose2 kAtQ{{0.10, 0.45}, -45.0 * kDeg};  // the robot, front-left of the box
const std::vector<Eigen::Vector2d> kSeenFrom = {{0.17, 0.0}, {0.22, 0.33}};  // O's and Q's sensors

// Every move of the way keeps the body's circle clear of the bound (a start nearer than
// that: the first move comes no nearer).
void ExpectClearWay(const FurtherView& view, const Pose2& start, const FurtherViewConfig& c) {
  ASSERT_FALSE(view.waypoints.empty());
  EXPECT_EQ((view.waypoints.back().position_m - view.pose.position_m).norm(), 0.0);
  Eigen::Vector2d from = start.position_m;
  const double clear = c.body_radius_m + c.clearance_m;
  for (size_t k = 0; k < view.waypoints.size(); ++k) {
    const Eigen::Vector2d to = view.waypoints[k].position_m;
    for (double t = 0.0; t <= 1.0; t += 0.01) {
      const double d = DistanceToPolygon(kBound, from + t * (to - from));
      if (k > 0) {
        EXPECT_GE(d, clear - 1e-6) << k << " " << t;
      } else {
        EXPECT_GE(d, std::min(clear, DistanceToPolygon(kBound, start.position_m) - 0.006)) << t;
      }
    }
    from = to;
  }
}

TEST(PlanFurtherView, LooksAtTheNearestSideAPartnerWouldFace) {
  // Seen: the front (-X) and the right (-Y). Missing: the back (their front's partner) and
  // the left (the right's); from Q the left is nearer round the object.
  const FurtherViewConfig config;
  const FurtherView dut = PlanFurtherView({BoxFace({-1, 0}), BoxFace({0, -1})}, kBound, 0.15, 0.0,
                                          kSeenFrom, kAtQ, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(dut.ok) << dut.message;
  EXPECT_EQ(dut.for_face, 1);
  EXPECT_NEAR(dut.looks_along_W.y(), 1.0, 1e-9);
  EXPECT_NEAR(dut.pose.yaw_rad, -90.0 * kDeg, 1e-9);  // looking back at the box
  // The nearest such pose: the bound seen whole with the margin, the body clear of it.
  ObjectExtent extent{{0.47, 0.16}, {0.70, 0.16}, 0.15, 0.0};
  ObservationPlannerConfig narrowed = Sensor();
  narrowed.half_horizontal_fov_rad -= config.fov_margin_rad;
  EXPECT_TRUE(CheckView(extent, dut.pose, narrowed).ok());
  EXPECT_GE(DistanceToPolygon(kBound, dut.pose.position_m),
            config.body_radius_m + config.clearance_m - 1e-9);
  const Pose2 nearer{dut.pose.position_m - Eigen::Vector2d(0, 0.02), dut.pose.yaw_rad};
  EXPECT_FALSE(CheckView(extent, nearer, narrowed).ok() &&
               DistanceToPolygon(kBound, nearer.position_m) >=
                   config.body_radius_m + config.clearance_m);
  ExpectClearWay(dut, kAtQ, config);
}

TEST(PlanFurtherView, ASideLookedAtIsNotLookedAtAgainAndTheWayGoesTheShortSide) {
  // A view from the left already: the back is next, round by the left (the shorter way).
  std::vector<Eigen::Vector2d> seen = kSeenFrom;
  seen.emplace_back(0.5725, 0.60);
  const FurtherViewConfig config;
  const FurtherView dut = PlanFurtherView({BoxFace({-1, 0}), BoxFace({0, -1})}, kBound, 0.15, 0.0,
                                          seen, kAtQ, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(dut.ok) << dut.message;
  EXPECT_EQ(dut.for_face, 0);
  EXPECT_NEAR(dut.looks_along_W.x(), 1.0, 1e-9);
  EXPECT_GT(dut.pose.position_m.x(), 0.70);
  EXPECT_GE(dut.waypoints.size(), 3u);  // 136 deg round, in moves of at most 20 deg
  for (const Pose2& w : dut.waypoints) EXPECT_GT(w.position_m.y(), -0.05);
  ExpectClearWay(dut, kAtQ, config);
}

TEST(PlanFurtherView, NoneWhenEveryPartnerWasSeenOrNoPoseFits) {
  const FurtherViewConfig config;
  const FurtherView all =
      PlanFurtherView({BoxFace({-1, 0}), BoxFace({1, 0}), BoxFace({0, -1}), BoxFace({0, 1})},
                      kBound, 0.15, 0.0, kSeenFrom, kAtQ, 18.4 * kDeg, Sensor(), config);
  EXPECT_FALSE(all.ok);
  EXPECT_NE(all.message.find("every face's partner"), std::string::npos) << all.message;
  // A partner within the cone counts: a face 10 deg off the front's opposite.
  const Eigen::Vector2d off(std::cos(10 * kDeg), std::sin(10 * kDeg));
  EXPECT_FALSE(PlanFurtherView({BoxFace({-1, 0}), BoxFace(off)}, kBound, 0.15, 0.0, kSeenFrom, kAtQ,
                               18.4 * kDeg, Sensor(), config)
                   .ok);
  FurtherViewConfig close = config;
  close.max_range_m =
      0.40;  // nowhere within 0.4 m of the centre is the body clear and the box seen
  const FurtherView none = PlanFurtherView({BoxFace({-1, 0})}, kBound, 0.15, 0.0, kSeenFrom, kAtQ,
                                           18.4 * kDeg, Sensor(), close);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("no pose within"), std::string::npos) << none.message;
  EXPECT_FALSE(PlanFurtherView({BoxFace({-1, 0})}, {}, 0.15, 0.0, kSeenFrom, kAtQ, 18.4 * kDeg,
                               Sensor(), config)
                   .ok);
}

TEST(PlanFurtherView, RejectsABadConfig) {
  FurtherViewConfig c;
  c.max_views = -1;
  EXPECT_THROW(ValidateConfig(c), InputError);
  c = {};
  c.max_step_rad = 0.0;
  EXPECT_THROW(ValidateConfig(c), InputError);
  c = {};
  c.body_radius_m = std::nan("");
  EXPECT_THROW(ValidateConfig(c), InputError);
}

}  // namespace
}  // namespace planegrip::planning
