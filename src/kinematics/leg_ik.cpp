#include "planegrip/kinematics/leg_ik.hpp"

#include <cmath>

#include "planegrip/core/pose.hpp"

namespace planegrip::kinematics {

std::string to_string(IkStatus status) {
  switch (status) {
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kOutsideJointLimits:
      return "outside_joint_limits";
    case IkStatus::kOk:
      return "ok";
  }
  return "unknown";
}

LegIkResult SolveLegIk(const LegModel& leg, const Eigen::Vector3d& p_BT, double hand_yaw_rad) {
  LegIkResult result;
  const double l1 = leg.upper_arm_m, l2 = leg.forearm_m;
  // The wrist, behind the tip along the hand's (level) direction.
  const Eigen::Vector3d u(std::cos(hand_yaw_rad), std::sin(hand_yaw_rad), 0.0);
  const Eigen::Vector3d p_BW = p_BT - leg.hand_m * u;
  const Eigen::Vector3d d = p_BW - leg.p_BH;
  const double horizontal = d.head<2>().norm(), vertical = d.z();
  const double reach2 = horizontal * horizontal + vertical * vertical;
  const double cos_elbow = (reach2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  constexpr double kEps = 1e-12;
  if (cos_elbow > 1.0 + kEps || cos_elbow < -1.0 - kEps) {
    result.reason = cos_elbow > 1.0 ? "the target is beyond the leg's reach"
                                    : "the target is too close to the hip";
    return result;
  }
  const double elbow_magnitude = std::acos(std::clamp(cos_elbow, -1.0, 1.0));
  const double azimuth = horizontal > 1e-12 ? std::atan2(d.y(), d.x()) : 0.0;
  for (bool back : {false, true}) {
    const double yaw = WrapAngle(back ? azimuth + M_PI : azimuth);
    const double r = back ? -horizontal : horizontal;  // reach along the leg's heading
    for (bool up : {true, false}) {
      // Elbow up: the forearm bends down from an upper arm raised above the wrist line.
      const double elbow = up ? -elbow_magnitude : elbow_magnitude;
      const double shoulder =
          std::atan2(vertical, r) - std::atan2(l2 * std::sin(elbow), l1 + l2 * std::cos(elbow));
      LegIkSolution s;
      s.q = {yaw, WrapAngle(shoulder), elbow, WrapAngle(hand_yaw_rad - yaw)};
      s.elbow_up = up;
      s.reaching_back = back;
      s.within_limits = true;
      for (int j = 0; j < 4; ++j)
        s.within_limits = s.within_limits && leg.limits[j].Contains(s.q[j]);
      if (s.within_limits && result.best < 0)
        result.best = static_cast<int>(result.solutions.size());
      result.solutions.push_back(s);
      if (elbow_magnitude < 1e-12) break;  // straight: up and down coincide
    }
  }
  if (result.best >= 0) {
    result.status = IkStatus::kOk;
  } else {
    result.status = IkStatus::kOutsideJointLimits;
    result.reason = "every branch that reaches the target breaks a joint limit";
  }
  return result;
}

}  // namespace planegrip::kinematics
