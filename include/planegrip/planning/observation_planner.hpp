#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "planegrip/core/pose.hpp"

namespace planegrip::planning {

/// Settings of the observation planner (paper, Section 4). Defaults are the paper's robot
/// and sensor (Sections 4.2 and 5.1); the program fills them from the robot and sensor files.
struct ObservationPlannerConfig {
  double sensor_height_m = 0.163;                 ///< H_s, above the floor
  double sensor_forward_m = 0.170;                ///< the sensor's offset ahead of the robot centre
  double sensor_pitch_rad = 10.0 * M_PI / 180.0;  ///< theta_s, downwards
  double vertical_fov_rad = 45.0 * M_PI / 180.0;  ///< theta_v, the full angle
  /// theta_h, half the horizontal angle; the paper computes with 31 deg for its 60 deg sensor.
  double half_horizontal_fov_rad = 31.0 * M_PI / 180.0;
  double margin_m = 0.020;                ///< m, below the object's bottom
  double phi_rad = 135.0 * M_PI / 180.0;  ///< phi, sensor axis to front face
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
  bool front_in_horizontal_fov = false;   ///< both end points within +-theta_h
  bool height_in_vertical_fov = false;    ///< top and bottom of both ends within +-theta_v / 2
  double max_horizontal_angle_rad = 0.0;  ///< of the front face's corners off the axis
  double max_vertical_angle_rad = 0.0;
  bool ok() const { return front_in_horizontal_fov && height_in_vertical_fov; }
};

enum class ObservationStatus {
  kInvalidExtent,    ///< no width or no height: nothing to plan for
  kTopNeverInView,   ///< the object is taller than the sensor and the view points down
  kViewCheckFailed,  ///< computed, but the object is not seen whole from P or Q (see checks)
  kOk,
};
std::string to_string(ObservationStatus status);

/// The observation positions (paper, Eqs. 1-9). Lengths in metres, angles in radians.
struct ObservationPlan {
  ObservationStatus status = ObservationStatus::kInvalidExtent;
  double height_m = 0.0;  ///< H_o, Eq. (1)
  double width_m = 0.0;   ///< W, Eq. (2)
  double d_b_m = 0.0;     ///< Eq. (3): nearest distance that sees the bottom (plus m)
  double d_t_m = 0.0;     ///< Eq. (4): farthest distance that sees the top (infinity: any)
  bool d_t_is_lower_bound = false;  ///< the object is taller than the sensor: D >= D_t
  double d_h_m = 0.0;               ///< Eq. (5): nearest distance that sees the whole front face
  double d_m = 0.0;                 ///< D
  bool fallback = false;            ///< D = (D_b + D_h) / 2 because max(D_b, D_h) >= D_t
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

/// Settings of the staged approach to the grip pose R (a pre-grip view G on the way).
struct PreGripConfig {
  int max_views = 2;  ///< views from G at most (0: drive to R blind, as the paper does)
  /// Go to G again and look again while a view's correction is larger than these: the robot
  /// was far from G, and may have seen the face only in part. Not for small corrections: the
  /// base turns on the spot towards any target, and a hop of a few centimetres sideways is
  /// two quarter turns, whose slip costs more than the hop gains (at 5 times the default slip,
  /// 30 runs: 26 carried repeating above 10 mm or 30 mm, 27 above 50 mm or with one view).
  double repeat_above_m = 0.050;
  double repeat_above_rad = 5.0 * M_PI / 180.0;
  double fov_margin_rad = 3.0 * M_PI / 180.0;  ///< the face's ends this far inside the image
  double min_range_m = 0.15;                   ///< the face at least this far from the sensor
  double max_back_off_m = 0.8;                 ///< G at most this far behind R
};
/// Throws InputError naming the field when a setting is out of range.
void ValidateConfig(const PreGripConfig& config);

/// A pre-grip pose: R moved back along its heading until the face it looks at is seen whole.
struct PreGripView {
  bool ok = false;
  Pose2 pose;               ///< G
  double back_off_m = 0.0;  ///< from R
  int face = -1;            ///< the face seen (index into the faces given)
  ViewCheck check;
  std::string message;  ///< when not ok, why
};

/// An upright face by its outline: normal (unit, out of the object) and corners in W.
struct FaceOutline {
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitX();
  std::vector<Eigen::Vector3d> hull_W;
  double area_m2 = 0.0;
};

/// The pre-grip pose for a grip pose X_WR: on R's heading, behind it, the nearest (in 5 mm
/// steps) from which the sensor sees the largest face that turns towards R's heading (within
/// 60 deg) whole: both its ends within the horizontal field of view less the margin, top and
/// bottom in the vertical one, and at least min_range_m away. Not ok when no face faces R, or
/// no pose within max_back_off_m sees it.
PreGripView PlanPreGripView(const Pose2& X_WR, const std::vector<FaceOutline>& faces,
                            const ObservationPlannerConfig& sensor, const PreGripConfig& config);

/// How far to back off along the robot's heading (from `robot_W`, its camera at `sensor_W`)
/// so that an object's front seen from l_W to r_W (width_m), stretched on each side the image
/// cut by a quarter of its width (at least 50 mm), fits the horizontal field of view with
/// 20 mm to spare: in [0.05, max_back_off_m].
double BackOffForCutFront(const Eigen::Vector2d& l_W, const Eigen::Vector2d& r_W, double width_m,
                          bool cut_left, bool cut_right, const Pose2& robot_W,
                          const Eigen::Vector2d& sensor_W, double half_horizontal_fov_rad,
                          double max_back_off_m);

/// Settings of the further views: where O, P and Q (and earlier further views) leave no
/// grippable pair, look from around the object at a side none of them saw.
struct FurtherViewConfig {
  int max_views = 2;  ///< further views at most (0: end in no_grippable_pair, as the paper does)
  /// A side counts as looked at when a view was taken from within this angle of it (seen
  /// from the object's centre): it is not looked at again.
  double looked_within_rad = 30.0 * M_PI / 180.0;
  double body_radius_m = 0.29;  ///< the robot's footprint's circumradius, for the path's clearance
  double clearance_m = 0.10;    ///< kept between the body's circle and the footprint's bound
  double fov_margin_rad = 3.0 * M_PI / 180.0;  ///< the bound's extremes this far inside the image
  double max_range_m = 1.5;  ///< the pose at most this far from the object's centre
  double max_step_rad = 20.0 * M_PI / 180.0;  ///< around the object, in moves of at most this
  /// The view turns from square on to the missing side by up to this, so that a face the map
  /// has (at least known_min_area_m2, its normal within known_within_rad of the view) is seen
  /// too and the view can be registered to the map.
  double max_turn_to_known_rad = 45.0 * M_PI / 180.0;
  double known_within_rad = 55.0 * M_PI / 180.0;
  double known_min_area_m2 = 0.01;
};
/// Throws InputError naming the field when a setting is out of range.
void ValidateConfig(const FurtherViewConfig& config);

/// A further view: the pose, and the way there around the object.
struct FurtherView {
  bool ok = false;
  Pose2 pose;
  std::vector<Pose2> waypoints;                             ///< in order, the last the pose itself
  Eigen::Vector2d looks_along_W = Eigen::Vector2d::Zero();  ///< the side looked at (unit, outward)
  int for_face = -1;    ///< the face whose partner it looks for (index into the faces given)
  std::string message;  ///< when not ok, why
};

/// Plans a further view. The sides looked for: for each upright face (by its normal n), the
/// side a grip partner would face, -n, when no face's normal is within `partner_within_rad`
/// of it (the friction cone's half angle) and no earlier view (`seen_from_W`, sensor
/// positions) looked from within looked_within_rad of it. Of those, the nearest to the robot
/// around the object. The pose looks at the bound's centre along -side, the nearest at which the
/// bound's extremes and the object's height fit the view (less the margin) and the body's
/// circle clears the bound; the way there goes round the object on a circle that keeps it clear.
/// Not ok when every face has its partner or every missing side was looked at, or no pose or
/// way is clear.
FurtherView PlanFurtherView(const std::vector<FaceOutline>& faces,
                            const std::vector<Eigen::Vector2d>& bound_W, double top_z_m,
                            double bottom_z_m, const std::vector<Eigen::Vector2d>& seen_from_W,
                            const Pose2& robot_W, double partner_within_rad,
                            const ObservationPlannerConfig& sensor,
                            const FurtherViewConfig& config);

}  // namespace planegrip::planning
