#include <gtest/gtest.h>

#include <cmath>

#include "planegrip/hw/link_robot.hpp"
#include "planegrip/robot/robot.hpp"

namespace planegrip::robot {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(PlanBaseMove, TurnsTowardsTheTargetDrivesAndTurnsToItsHeading) {
  const BaseMove move = PlanBaseMove({{0.0, 0.0}, 0.0}, {{1.0, 1.0}, 90 * kDeg});
  EXPECT_NEAR(move.first_turn_rad, 45 * kDeg, 1e-12);
  EXPECT_NEAR(move.distance_m, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(move.last_turn_rad, 45 * kDeg, 1e-12);
}

TEST(PlanBaseMove, ATargetBehindIsReachedBackingUpNotTurningRound) {
  const BaseMove back = PlanBaseMove({{1.0, 0.0}, 0.0}, {{0.95, 0.0}, 0.0});
  EXPECT_NEAR(back.first_turn_rad, 0.0, 1e-12);
  EXPECT_NEAR(back.distance_m, -0.05, 1e-12);
  EXPECT_NEAR(back.last_turn_rad, 0.0, 1e-12);
  // A turn on the spot: no drive, the whole turn last, the short way round.
  const BaseMove spin = PlanBaseMove({{0.0, 0.0}, 170 * kDeg}, {{0.0, 0.0}, -170 * kDeg});
  EXPECT_EQ(spin.distance_m, 0.0);
  EXPECT_NEAR(spin.first_turn_rad + spin.last_turn_rad, 20 * kDeg, 1e-12);
}

TEST(MoveDuration, IsTheTurnsAtTheTurnRateAndTheDriveAtTheSpeed) {
  const BaseMove move{0.5, -0.4, -0.25};
  EXPECT_NEAR(MoveDuration(move, {0.2, 0.5}), (0.5 + 0.25) / 0.5 + 0.4 / 0.2, 1e-12);
  // The link asks the controller for the same speeds the console paces a simulated move at.
  const hw::LinkConfig link;
  EXPECT_EQ(link.move_speed_m_s, BaseSpeeds{}.forward_m_s);
  EXPECT_EQ(link.turn_rate_rad_s, BaseSpeeds{}.turn_rad_s);
}

}  // namespace
}  // namespace planegrip::robot
