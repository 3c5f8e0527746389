#include "planegrip/planning/grip_motion.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <optional>

#include "planegrip/core/error.hpp"
#include "planegrip/kinematics/leg_ik.hpp"

namespace planegrip::planning {
namespace {

// The branch within limits that puts the tip at p_BT, nearest in joint space to `near`.
std::optional<std::array<double, 4>> NearestSolution(const kinematics::LegModel& leg,
                                                     const Eigen::Vector3d& p_BT, double yaw,
                                                     const std::array<double, 4>& near) {
  const kinematics::LegIkResult ik = kinematics::SolveLegIk(leg, p_BT, yaw);
  std::optional<std::array<double, 4>> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& s : ik.solutions) {
    if (!s.within_limits) continue;
    double d = 0.0;
    for (int j = 0; j < 4; ++j) d += std::abs(WrapAngle(s.q[j] - near[j]));
    if (d < best_distance) best_distance = d, best = s.q;
  }
  return best;
}

}  // namespace

std::string to_string(GripMotionStatus status) {
  switch (status) {
    case GripMotionStatus::kOpenUnreachable:
      return "open_unreachable";
    case GripMotionStatus::kLiftUnreachable:
      return "lift_unreachable";
    case GripMotionStatus::kOk:
      return "ok";
  }
  return "unknown";
}

void ValidateConfig(const GripMotionConfig& c) {
  const auto fail = [](const std::string& field, const std::string& range) {
    throw InputError("grip motion: " + field + " must be " + range);
  };
  if (!(c.above_top_m >= 0.0 && c.above_top_m <= 0.2)) fail("above_top_m", "in [0, 0.2]");
  if (!(c.squeeze_force_n > 0.0 && c.squeeze_force_n <= 200.0))
    fail("squeeze_force_n", "in (0, 200]");
  if (!(c.contact_force_n > 0.0 && c.contact_force_n < c.squeeze_force_n)) {
    fail("contact_force_n", "in (0, squeeze_force_n)");
  }
  if (!(c.close_speed_m_s > 0.0 && c.close_speed_m_s <= 1.0)) fail("close_speed_m_s", "in (0, 1]");
  if (!(c.servo_stiffness_nm_per_rad > 0.0 && std::isfinite(c.servo_stiffness_nm_per_rad))) {
    fail("servo_stiffness_nm_per_rad", "positive");
  }
  if (!(std::abs(c.carry_m) <= 10.0)) fail("carry_m", "in [-10, 10]");
}

std::array<double, 4> SqueezeTargets(const kinematics::LegModel& leg,
                                     const std::array<double, 4>& q, const Eigen::Vector3d& push,
                                     double force_n, double stiffness_nm_per_rad) {
  const Eigen::Vector4d dq =
      TipJacobian(leg, q).transpose() * (force_n * push) / stiffness_nm_per_rad;
  std::array<double, 4> target = q;
  for (int j = 0; j < 4; ++j) target[j] += dq[j];
  return target;
}

bool NearestLegIk(const kinematics::LegModel& leg, const Eigen::Vector3d& p_BT, double yaw,
                  const std::array<double, 4>& near, std::array<double, 4>* q) {
  const auto best = NearestSolution(leg, p_BT, yaw, near);
  if (best) *q = *best;
  return best.has_value();
}

Eigen::Matrix<double, 3, 4> TipJacobian(const kinematics::LegModel& leg,
                                        const std::array<double, 4>& q) {
  constexpr double kStep = 1e-6;
  Eigen::Matrix<double, 3, 4> J;
  for (int j = 0; j < 4; ++j) {
    std::array<double, 4> plus = q, minus = q;
    plus[j] += kStep;
    minus[j] -= kStep;
    J.col(j) = (kinematics::ForwardKinematics(leg, plus).translation() -
                kinematics::ForwardKinematics(leg, minus).translation()) /
               (2.0 * kStep);
  }
  return J;
}

GripMotion PlanGripMotion(const GripPlan& plan, double object_top_z_m,
                          const kinematics::RobotModel& robot, const GripPlannerConfig& grip,
                          const GripMotionConfig& config) {
  ValidateConfig(grip);
  ValidateConfig(config);
  if (plan.status != GripStatus::kOk) {
    throw std::invalid_argument("PlanGripMotion: the grip plan's status is " +
                                to_string(plan.status));
  }
  GripMotion motion;
  motion.stowed = kinematics::StowedPosture();
  motion.contact = {plan.q_left, plan.q_right};
  motion.config = config;
  // At least the push the chosen pair needs for the believed weight (its squeeze line's lean
  // and the believed friction): a wedge needs more than a parallel pair.
  if (plan.friction.holds && plan.friction.squeeze_n > config.squeeze_force_n) {
    motion.config.squeeze_force_n = plan.friction.squeeze_n;
  }
  motion.open_clearance_m = grip.approach_clearance_m;
  motion.reach_past_m = grip.reach_past_m;
  motion.lift_m = grip.lift_m;
  motion.turned = motion.above = motion.open = motion.squeeze = motion.lifted = motion.contact;

  // Both hands at their contacts, in B: each pushes at the other.
  const Eigen::Isometry3d X_BT_left =
      kinematics::ForwardKinematics(robot.legs[robot.left_hand], plan.q_left);
  const Eigen::Isometry3d X_BT_right =
      kinematics::ForwardKinematics(robot.legs[robot.right_hand], plan.q_right);
  for (const bool left : {true, false}) {
    const kinematics::LegModel& leg = robot.legs[left ? robot.left_hand : robot.right_hand];
    const std::string side = left ? "left" : "right";
    const std::array<double, 4>& q_contact = left ? plan.q_left : plan.q_right;
    const Eigen::Isometry3d& X_BT = left ? X_BT_left : X_BT_right;
    const Eigen::Vector3d tip = X_BT.translation();
    // The hand pushes along AB, at the other hand's contact; it points as the plan turned it
    // (along AB, or flat on a face that is not parallel to the other).
    Eigen::Vector3d push = (left ? X_BT_right : X_BT_left).translation() - tip;
    push.z() = 0.0;
    push.normalize();
    const Eigen::Vector3d heading = X_BT.linear().col(0);
    const double yaw = std::atan2(heading.y(), heading.x());
    (left ? motion.tip_left_B : motion.tip_right_B) = tip;
    (left ? motion.push_left_B : motion.push_right_B) = push;
    (left ? motion.yaw_left_rad : motion.yaw_right_rad) = yaw;

    const Eigen::Vector3d open_tip = tip - grip.approach_clearance_m * push;
    const auto open = NearestSolution(leg, open_tip, yaw, q_contact);
    if (!open) {
      motion.status = GripMotionStatus::kOpenUnreachable;
      motion.message =
          side + " hand cannot wait " +
          std::to_string(static_cast<int>(std::lround(grip.approach_clearance_m * 1000))) +
          " mm outside its face";
      return motion;
    }
    // Above the open posture: as high over the object's top as the arm reaches, in 1 cm
    // steps down to the open posture itself.
    std::array<double, 4> above = *open;
    for (double z = object_top_z_m + config.above_top_m; z > open_tip.z(); z -= 0.01) {
      if (const auto q = NearestSolution(leg, {open_tip.x(), open_tip.y(), z}, yaw, *open)) {
        above = *q;
        break;
      }
    }
    // Squeeze: servo targets beyond the face, so that the blocked tip pushes with F.
    const std::array<double, 4> squeeze = SqueezeTargets(
        leg, q_contact, push, motion.config.squeeze_force_n, config.servo_stiffness_nm_per_rad);
    const auto raised =
        NearestSolution(leg, tip + Eigen::Vector3d(0, 0, grip.lift_m), yaw, q_contact);
    if (!raised) {
      motion.status = GripMotionStatus::kLiftUnreachable;
      motion.message = side + " hand cannot rise " +
                       std::to_string(static_cast<int>(std::lround(grip.lift_m * 1000))) +
                       " mm from its face centre";
      return motion;
    }
    const std::array<double, 4> lifted = SqueezeTargets(
        leg, *raised, push, motion.config.squeeze_force_n, config.servo_stiffness_nm_per_rad);
    (left ? motion.open.left : motion.open.right) = *open;
    (left ? motion.above.left : motion.above.right) = above;
    // Turned: the stowed arm swung about the hip (and the wrist) to the heading of "above".
    std::array<double, 4> turned = motion.stowed.left;
    turned[0] = above[0];
    turned[3] = above[3];
    (left ? motion.turned.left : motion.turned.right) = turned;
    (left ? motion.squeeze.left : motion.squeeze.right) = squeeze;
    (left ? motion.lifted.left : motion.lifted.right) = lifted;
  }
  motion.message = "ok";
  return motion;
}

}  // namespace planegrip::planning
