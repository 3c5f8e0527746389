#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/planning/grip_planner.hpp"

namespace planegrip::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

// An upright face's outward normal at `heading` (rad) in the floor plane.
Eigen::Vector3d Normal(double heading) { return {std::cos(heading), std::sin(heading), 0.0}; }

// Faces a (normal towards -X, turned by +beta) and b (towards +X, turned by +beta): a wedge
// whose two faces each lean beta off the squeeze line, closing towards +Y.
std::pair<Eigen::Vector3d, Eigen::Vector3d> Wedge(double beta) {
  return {Normal(M_PI - beta), Normal(beta)};
}

GripPlannerConfig Friction(double mu, double safety, double mass_kg) {
  GripPlannerConfig c;
  c.friction = mu;
  c.friction_safety = safety;
  c.believed_mass_kg = mass_kg;
  return c;
}

TEST(FrictionGripOf, ParallelFacesHoldWithTheWholeConeAsMargin) {
  const FrictionGrip g = FrictionGripOf(Normal(M_PI), Normal(0.0), Friction(0.6, 1.5, 0.4));
  EXPECT_TRUE(g.holds);
  EXPECT_NEAR(g.deviation_rad, 0.0, 1e-12);
  EXPECT_NEAR(g.margin_rad, std::atan(0.4), 1e-12);  // atan(0.6 / 1.5)
  // Each hand carries half the weight by friction: 0.4 kg x 9.81 / 2 / 0.4 = 4.905 N.
  EXPECT_NEAR(g.squeeze_n, 4.905, 1e-9);
  EXPECT_NEAR(g.line.x(), 1.0, 1e-12);  // from a (normal -X) across to b
}

TEST(FrictionGripOf, FacesEitherSideOfTheConesLimit) {
  // mu' = 0.6 / 1.5 = 0.4: the cones' half-angle is atan 0.4 = 21.80 deg.
  const double limit = std::atan(0.4);
  const auto [a_in, b_in] = Wedge(limit - 0.5 * kDeg);
  const FrictionGrip inside = FrictionGripOf(a_in, b_in, Friction(0.6, 1.5, 0.4));
  EXPECT_TRUE(inside.holds);
  EXPECT_NEAR(inside.deviation_rad, limit - 0.5 * kDeg, 1e-9);
  EXPECT_NEAR(inside.margin_rad, 0.5 * kDeg, 1e-9);
  EXPECT_TRUE(std::isfinite(inside.squeeze_n));
  EXPECT_GT(inside.squeeze_n, 20.0);  // near the limit the push grows without bound
  const auto [a_out, b_out] = Wedge(limit + 0.5 * kDeg);
  const FrictionGrip outside = FrictionGripOf(a_out, b_out, Friction(0.6, 1.5, 0.4));
  EXPECT_FALSE(outside.holds);
  EXPECT_NEAR(outside.margin_rad, -0.5 * kDeg, 1e-9);
  EXPECT_TRUE(std::isinf(outside.squeeze_n));
  // The same faces hold with less of a safety factor.
  EXPECT_TRUE(FrictionGripOf(a_out, b_out, Friction(0.6, 1.2, 0.4)).holds);
}

TEST(FrictionGripOf, ConesThatNeverOverlap) {
  // Two faces at right angles (a box's front and side): 45 deg off any line between them.
  const FrictionGrip corner =
      FrictionGripOf(Normal(M_PI), Normal(M_PI / 2), Friction(0.6, 1.5, 0.4));
  EXPECT_FALSE(corner.holds);
  EXPECT_NEAR(corner.deviation_rad, 45.0 * kDeg, 1e-9);
  // Even friction 0.9 without a safety factor (cones of 42 deg) does not reach.
  EXPECT_FALSE(FrictionGripOf(Normal(M_PI), Normal(M_PI / 2), Friction(0.9, 1.0, 0.4)).holds);
  // Two faces facing the same way: nothing to squeeze between.
  const FrictionGrip same = FrictionGripOf(Normal(0.0), Normal(0.0), Friction(0.6, 1.5, 0.4));
  EXPECT_FALSE(same.holds);
}

TEST(FrictionGripOf, TheSqueezeAWedgeNeedsAgainstAHandComputation) {
  // A wedge whose faces lean 10 deg off the squeeze line, friction 0.6 with a safety factor
  // of 1.5 (mu' = 0.4), 0.4 kg. By hand: each push N along its inward normal leaves the
  // object a net push of 2 N sin 10 deg out of the wedge, which friction along each face takes
  // as N tan 10 deg = 0.17633 N; with the half weight 1.962 N beside it, friction needs
  // 0.4 N >= sqrt((0.17633 N)^2 + 1.962^2), N >= 1.962 / sqrt(0.16 - 0.031091) = 5.4644 N.
  const auto [a, b] = Wedge(10.0 * kDeg);
  const FrictionGrip g = FrictionGripOf(a, b, Friction(0.6, 1.5, 0.4));
  ASSERT_TRUE(g.holds);
  EXPECT_NEAR(g.deviation_rad, 10.0 * kDeg, 1e-9);
  EXPECT_NEAR(g.squeeze_n, 5.4644, 5e-4);
  EXPECT_NEAR(g.margin_rad, std::atan(0.4) - 10.0 * kDeg, 1e-9);
  // The squeeze line runs from a across to b, between the two normals' directions.
  EXPECT_NEAR(g.line.x(), 1.0, 1e-9);
  EXPECT_NEAR(g.line.y(), 0.0, 1e-9);
}

TEST(FrictionGripOf, BadFrictionSettingsAreNamed) {
  GripPlannerConfig bad;
  bad.friction = 0.0;
  EXPECT_ANY_THROW(ValidateConfig(bad));
  bad = {};
  bad.friction_safety = 0.5;
  EXPECT_ANY_THROW(ValidateConfig(bad));
  bad = {};
  bad.believed_mass_kg = NAN;
  EXPECT_ANY_THROW(ValidateConfig(bad));
}

}  // namespace
}  // namespace planegrip::planning
