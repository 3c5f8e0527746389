#pragma once

#include <Eigen/Core>
#include <string>

#include "planegrip/core/pose.hpp"

namespace planegrip::planning {

/// Settings of the observation planner (paper, Section 4). Defaults are the paper's robot
/// and sensor (Sections 4.2 and 5.1); the program fills them from the robot and sensor files.
struct ObservationPlannerConfig {
  double sensor_height_m = 0.163;   ///< H_s, above the floor
  double sensor_forward_m = 0.170;  ///< the sensor's offset ahead of the robot centre
  double sensor_pitch_rad = 10.0 * M_PI / 180.0;       ///< theta_s, downwards
  double vertical_fov_rad = 45.0 * M_PI / 180.0;       ///< theta_v, the full angle
  /// theta_h, half the horizontal angle; the paper computes with 31 deg for its 60 deg sensor.
  double half_horizontal_fov_rad = 31.0 * M_PI / 180.0;
  double margin_m = 0.020;                              ///< m, below the object's bottom
  double phi_rad = 135.0 * M_PI / 180.0;                ///< phi, sensor axis to front face
};

/// Throws InputError naming the field when a setting is out of range.
void ValidateConfig(const ObservationPlannerConfig& config);

/// What the first view tells of the object (paper, Fig. 3): the left and right end points of
/// its front face on the floor plane (W), and its top and bottom heights.
struct ObjectExtent {
  Eigen::Vector2d l_W = Eigen::Vector2d::Zero();
  Eigen::Vector2d r_W = Eigen::Vector2d::Zero();
  double top_z_m = 0.0;
  double bottom_z_m = 0.0;
};

/// Whether an object's front face is seen whole from one pose.
struct ViewCheck {
  bool front_in_horizontal_fov = false;  ///< both end points within +-theta_h
  bool height_in_vertical_fov = false;   ///< top and bottom of both ends within +-theta_v / 2
  double max_horizontal_angle_rad = 0.0; ///< of the front face's corners off the axis
  double max_vertical_angle_rad = 0.0;
  bool ok() const { return front_in_horizontal_fov && height_in_vertical_fov; }
};

enum class ObservationStatus {
  kInvalidExtent,   ///< no width or no height: nothing to plan for
  kTopNeverInView,  ///< the object is taller than the sensor and the view points down
  kViewCheckFailed, ///< computed, but the object is not seen whole from P or Q (see checks)
  kOk,
};
std::string to_string(ObservationStatus status);

/// The observation positions (paper, Eqs. 1-9). Lengths in metres, angles in radians.
struct ObservationPlan {
  ObservationStatus status = ObservationStatus::kInvalidExtent;
  double height_m = 0.0;   ///< H_o, Eq. (1)
  double width_m = 0.0;    ///< W, Eq. (2)
  double d_b_m = 0.0;      ///< Eq. (3): nearest distance that sees the bottom (plus m)
  double d_t_m = 0.0;      ///< Eq. (4): farthest distance that sees the top (infinity: any)
  bool d_t_is_lower_bound = false;  ///< the object is taller than the sensor: D >= D_t
  double d_h_m = 0.0;      ///< Eq. (5): nearest distance that sees the whole front face
  double d_m = 0.0;        ///< D
  bool fallback = false;   ///< D = (D_b + D_h) / 2 because max(D_b, D_h) >= D_t
  Eigen::Vector2d sensor_right_W = Eigen::Vector2d::Zero();  ///< C_r, Eq. (6)
  Eigen::Vector2d sensor_left_W = Eigen::Vector2d::Zero();   ///< C_l, Eq. (8)
  Pose2 right;  ///< P: the robot centre and heading for the right view
  Pose2 left;   ///< Q: the same for the left view
  ViewCheck check_right;
  ViewCheck check_left;
  std::string message;  ///< for a status other than kOk, what went wrong
};

/// Plans the right and left observation poses. For b_z = 0 Eqs. (3) and (4) are as printed;
/// in general they use the sensor's height above the object's bottom and top. D_t is
/// infinite when the sensor is above the top and the top of its view points upwards. When
/// the object is taller than the sensor and the view points upwards, Eq. (4) gives a
/// nearest distance instead, which D must also exceed. Each pose is checked by projecting
/// the front face into the sensor's view.
ObservationPlan PlanObservations(const ObjectExtent& extent,
                                 const ObservationPlannerConfig& config);

/// Projects the front face (l and r, from bottom to top) into the view of a sensor mounted on
/// a robot at X_WB and says whether it is seen whole.
ViewCheck CheckView(const ObjectExtent& extent, const Pose2& X_WB,
                    const ObservationPlannerConfig& config);

}  // namespace planegrip::planning
