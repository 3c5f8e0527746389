#include "planegrip/sim/tracked_base.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/core/error.hpp"

namespace planegrip::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Pose2 kP{{0.1547, -0.4503}, 45 * kDeg};  // the paper's O -> P move

TEST(TrackedBase, WithoutSlipItArrivesExactly) {
  TrackedBase dut(Pose2{}, SlipConfig{0, 0, 0, 0}, 1);
  const MoveRecord move = dut.MoveTo(kP);
  EXPECT_LT((dut.truth().position_m - kP.position_m).norm(), 1e-9);
  EXPECT_NEAR(dut.truth().yaw_rad, kP.yaw_rad, 1e-9);
  EXPECT_NEAR(move.distance_m, kP.position_m.norm(), 1e-12);
  EXPECT_NEAR(move.first_turn_rad, std::atan2(-0.4503, 0.1547), 1e-12);
}

TEST(TrackedBase, DefaultSlipGivesThePapersErrorsPerMove) {
  // Over many seeded O -> P moves: position errors of a few to ten millimetres, heading
  // errors under a degree (paper, Section 6.2 and Fig. 14).
  double sum_position = 0.0, sum_heading2 = 0.0;
  const int runs = 2000;
  for (int seed = 0; seed < runs; ++seed) {
    TrackedBase dut(Pose2{}, SlipConfig{}, static_cast<unsigned>(seed));
    dut.MoveTo(kP);
    EXPECT_EQ(dut.believed().position_m, kP.position_m);  // odometry believes the command
    sum_position += (dut.truth().position_m - kP.position_m).norm();
    const double heading = WrapAngle(dut.truth().yaw_rad - kP.yaw_rad);
    sum_heading2 += heading * heading;
  }
  const double mean_position = sum_position / runs;
  const double rms_heading = std::sqrt(sum_heading2 / runs);
  EXPECT_GT(mean_position, 0.005);
  EXPECT_LT(mean_position, 0.010);
  EXPECT_LT(rms_heading, 1.0 * kDeg);
  EXPECT_GT(rms_heading, 0.1 * kDeg);
}

TEST(TrackedBase, ErrorsAccumulateOverMoves) {
  // O -> P -> Q: the true pose at Q carries both moves' errors (paper: larger at the
  // third observation point).
  double at_p = 0.0, at_q = 0.0;
  const Pose2 q{{0.1547, 0.4503}, -45 * kDeg};
  for (int seed = 0; seed < 500; ++seed) {
    TrackedBase dut(Pose2{}, SlipConfig{}, static_cast<unsigned>(seed));
    dut.MoveTo(kP);
    at_p += (dut.truth().position_m - kP.position_m).norm();
    dut.MoveTo(q);
    at_q += (dut.truth().position_m - q.position_m).norm();
  }
  EXPECT_GT(at_q, 1.3 * at_p);
}

TEST(TrackedBase, TheSameSeedSlipsTheSameWay) {
  TrackedBase a(Pose2{}, SlipConfig{}, 7), b(Pose2{}, SlipConfig{}, 7), c(Pose2{}, SlipConfig{}, 8);
  a.MoveTo(kP), b.MoveTo(kP), c.MoveTo(kP);
  EXPECT_EQ(a.truth().position_m, b.truth().position_m);
  EXPECT_NE(a.truth().position_m, c.truth().position_m);
  EXPECT_THROW(TrackedBase(Pose2{}, SlipConfig{-1, 0, 0, 0}, 1), InputError);
}

TEST(ScaledSlip, ScalesEachOfTheFourSigmas) {
  SlipConfig slip{0.01, 0.02, 0.03, 0.04};
  const SlipConfig three = ScaledSlip(slip, 3.0);
  EXPECT_DOUBLE_EQ(three.distance_scale_sigma, 0.03);
  EXPECT_DOUBLE_EQ(three.turn_scale_sigma, 0.06);
  EXPECT_DOUBLE_EQ(three.drift_sigma_rad_per_m, 0.09);
  EXPECT_DOUBLE_EQ(three.turn_offset_sigma_rad, 0.12);
  const SlipConfig none = ScaledSlip(slip, 0.0);
  EXPECT_EQ(none.distance_scale_sigma + none.turn_scale_sigma + none.drift_sigma_rad_per_m +
                none.turn_offset_sigma_rad,
            0.0);
}

}  // namespace
}  // namespace planegrip::sim
