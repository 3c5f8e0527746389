#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "planegrip/kinematics/robot_model.hpp"

namespace planegrip::kinematics {

enum class IkStatus {
  kUnreachable,         ///< no branch reaches the target (too far, too near)
  kOutsideJointLimits,  ///< branches reach it, but none within the joint limits
  kOk,
};
std::string to_string(IkStatus status);

struct LegIkSolution {
  std::array<double, 4> q{};
  bool elbow_up = false;       ///< the elbow above the shoulder-wrist line
  bool reaching_back = false;  ///< the hip turned half a turn, the leg reaching over
  bool within_limits = false;
};

struct LegIkResult {
  IkStatus status = IkStatus::kUnreachable;
  std::vector<LegIkSolution> solutions;  ///< every branch that reaches, in or out of limits
  int best = -1;       ///< the first within limits (elbow up before down, forward before back)
  std::string reason;  ///< for a status other than kOk
};

/// Closed-form inverse kinematics: puts the leg's tip at p_BT with the (level) hand pointing
/// at azimuth `hand_yaw_rad` in B. The wrist is then at p_BT - L3 u; the hip yaw points the
/// leg at it (or away, reaching back), the shoulder and elbow solve the planar two-link
/// problem (elbow up and down), and the wrist yaw turns the hand to the azimuth. Returns
/// every branch (up to four) with whether it respects the joint limits.
LegIkResult SolveLegIk(const LegModel& leg, const Eigen::Vector3d& p_BT, double hand_yaw_rad);

}  // namespace planegrip::kinematics
