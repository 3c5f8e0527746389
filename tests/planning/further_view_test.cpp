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

// Whether the robot at X_WB sees every corner of the bound, top and bottom, with the margin.
bool SeesTheBound(const Pose2& X_WB, const FurtherViewConfig& config) {
  ObservationPlannerConfig narrowed = Sensor();
  narrowed.half_horizontal_fov_rad -= config.fov_margin_rad;
  for (const auto& p : kBound) {
    if (!CheckView({p, p, 0.15, 0.0}, X_WB, narrowed).ok()) return false;
  }
  return true;
}

// The angle of a direction, in degrees.
double Deg(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()) / kDeg; }

TEST(PlanFurtherView, LooksAtTheNearestSideAPartnerWouldFace) {
  // Seen: the front (-X) and the right (-Y). Missing: the back (their front's partner) and
  // the left (the right's); from Q the left is nearer round the object. Square on, the front
  // would be edge-on: the view turns towards the robot until the front is within 55 deg.
  const FurtherViewConfig config;
  const FurtherView dut = PlanFurtherView({BoxFace({-1, 0}), BoxFace({0, -1})}, kBound, 0.15, 0.0,
                                          kSeenFrom, kAtQ, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(dut.ok) << dut.message;
  EXPECT_EQ(dut.for_face, 1);
  EXPECT_NEAR(dut.looks_along_W.y(), 1.0, 1e-9);
  const Eigen::Vector2d view = -dut.pose.Heading();  // from the object to the robot
  EXPECT_GE(Deg(view), 90.0 + 30.0);                 // the front within 55 deg
  EXPECT_LE(Deg(view), 90.0 + 45.0);                 // the left within 45 deg
  // The nearest such pose: the bound seen whole with the margin, the body clear of it.
  const double clear = config.body_radius_m + config.clearance_m;
  EXPECT_TRUE(SeesTheBound(dut.pose, config));
  EXPECT_GE(DistanceToPolygon(kBound, dut.pose.position_m), clear - 1e-9);
  const Pose2 nearer{dut.pose.position_m - 0.02 * view, dut.pose.yaw_rad};
  EXPECT_FALSE(SeesTheBound(nearer, config) &&
               DistanceToPolygon(kBound, nearer.position_m) >= clear);
  ExpectClearWay(dut, kAtQ, config);
  // Not turned: square on to the left side.
  FurtherViewConfig square = config;
  square.max_turn_to_known_rad = 0.0;
  const FurtherView on = PlanFurtherView({BoxFace({-1, 0}), BoxFace({0, -1})}, kBound, 0.15, 0.0,
                                         kSeenFrom, kAtQ, 18.4 * kDeg, Sensor(), square);
  ASSERT_TRUE(on.ok) << on.message;
  EXPECT_NEAR(on.pose.yaw_rad, -90.0 * kDeg, 1e-9);
  EXPECT_TRUE(SeesTheBound(on.pose, square));
}

// When turning either way from square on brings a known face into view, the view turns
// towards the robot first (the shorter way round): from Q, front-left of the box, the left
// side between the seen front and back is looked at from nearer the front.
TEST(PlanFurtherView, TurnsTowardsTheRobotWhenEitherWaySeesAKnownFace) {
  const FurtherViewConfig config;
  const std::vector<FaceOutline> faces = {BoxFace({-1, 0}), BoxFace({1, 0}), BoxFace({0, -1})};
  const FurtherView dut =
      PlanFurtherView(faces, kBound, 0.15, 0.0, kSeenFrom, kAtQ, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(dut.ok) << dut.message;
  EXPECT_EQ(dut.for_face, 2);
  const Eigen::Vector2d view = -dut.pose.Heading();
  EXPECT_GT(Deg(view), 90.0 + 20.0);  // turned towards the front and the robot, not the back
  EXPECT_LE(Deg(view), 90.0 + 45.0);
  // From behind-left the same side is looked at from nearer the back.
  const Pose2 behind{{1.05, 0.45}, -135.0 * kDeg};
  const FurtherView other = PlanFurtherView(faces, kBound, 0.15, 0.0, {{0.17, 0.0}, {0.95, 0.35}},
                                            behind, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(other.ok) << other.message;
  EXPECT_LT(Deg(-other.pose.Heading()), 90.0 - 20.0);
}

TEST(PlanFurtherView, ASideLookedAtIsNotLookedAtAgainAndTheWayGoesTheShortSide) {
  // A view from the left already: the back is next, looked at from where the right face is
  // in view too, and reached round by the left (the shorter way), never past the front.
  std::vector<Eigen::Vector2d> seen = kSeenFrom;
  seen.emplace_back(0.5725, 0.60);
  const FurtherViewConfig config;
  const FurtherView dut = PlanFurtherView({BoxFace({-1, 0}), BoxFace({0, -1})}, kBound, 0.15, 0.0,
                                          seen, kAtQ, 18.4 * kDeg, Sensor(), config);
  ASSERT_TRUE(dut.ok) << dut.message;
  EXPECT_EQ(dut.for_face, 0);
  EXPECT_NEAR(dut.looks_along_W.x(), 1.0, 1e-9);
  const Eigen::Vector2d view = -dut.pose.Heading();
  EXPECT_LE(Deg(view), -90.0 + 55.0 + 1e-6);  // the right face within 55 deg
  EXPECT_GE(Deg(view), -45.0 - 1e-6);         // the back within 45 deg
  EXPECT_GT(dut.pose.position_m.x(), 0.70);
  EXPECT_GE(dut.waypoints.size(), 3u);  // over 130 deg round, in moves of at most 20 deg
  const Eigen::Vector2d centre(0.585, 0.0125);
  for (const Pose2& w : dut.waypoints) EXPECT_LT(std::abs(Deg(w.position_m - centre)), 140.0);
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
