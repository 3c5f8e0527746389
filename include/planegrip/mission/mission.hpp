#pragma once

#include <functional>
#include <string>
#include <vector>

#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/mapping/plane_map.hpp"
#include "planegrip/mapping/plane_registration.hpp"
#include "planegrip/mission/grip_controller.hpp"
#include "planegrip/perception/object_estimator.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/planning/grip_motion.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/planning/observation_planner.hpp"
#include "planegrip/robot/robot.hpp"

namespace planegrip::mission {

struct PhaseRecord {
  std::string name;
  double compute_ms = 0.0;  ///< the mission's own computation in this phase
  std::string note;
};

/// The settings of every stage the mission runs.
struct MissionConfig {
  MissionConfig() {
    grip.reach_past_m = 0.04;   // room to close onto a face the map misplaced
    grip.evaluate_all = false;  // the same plan from far fewer poses
  }

  perception::PlaneDetectorConfig detector = perception::DetectorPreset("paper");
  perception::ObjectEstimatorConfig object;
  mapping::PlaneMapConfig map;
  mapping::RegistrationConfig registration;
  bool correct_poses = true;  ///< register each later view's planes to the map
  /// Put the squeeze line through the seen footprint's centroid (the estimated centre of
  /// mass) rather than between the seen faces' centres (GripPlannerConfig::mass_centre_W).
  bool grip_through_centre = true;
  /// A face's ends (for registration) from its pixels this far above the floor, clear of
  /// the floor pixels that join it along the crease.
  double face_ends_above_m = 0.03;
  planning::ObservationPlannerConfig observation;
  planning::GripPlannerConfig grip;
  planning::GripMotionConfig motion;
  GripControllerConfig controller;
  /// The staged approach: look again from a pre-grip pose G behind R, correct the believed
  /// pose by the view, then close the rest (max_views 0: drive to R blind, as the paper does).
  planning::PreGripConfig pregrip;
  /// Where the fused views leave no grippable pair: look from around the object at the sides
  /// a partner would face (views "F1", "F2"...), then plan the grip again.
  planning::FurtherViewConfig further;
  /// The footprint's bound from the views (the grip and further-view planners keep clear of it).
  perception::FootprintBoundConfig footprint;
  bool right_first = true;  ///< O-P-Q (true) or O-Q-P
  /// When the object's front face reaches the side of the first view, back off this many
  /// times at most (each far enough for the front seen so far, stretched by a quarter on the
  /// cut side, to fit; up to max_back_off_m) and look again. Off by default: it measures an
  /// offset box's whole front, but the detector's fronts seen from 0.7 m and more come out in
  /// pieces, which cost the 500 mm box 4 grips in 20 (docs/BENCHMARK.md).
  int max_back_offs = 0;
  double max_back_off_m = 0.5;
  /// Called as each phase ends (for a program to show progress); may be empty.
  std::function<void(const PhaseRecord&)> on_phase;
};

/// Where a mission ended. Every failure is a named state, in which the arms are stowed;
/// the default is a failure.
enum class MissionState {
  kNoObjectInView,   ///< the first view shows no object on a floor
  kViewsNotPlanned,  ///< no observation poses for this object
  kNoGrippablePair,  ///< the fused faces offer no pair to grip
  kGripUnreachable,  ///< pairs exist, but no pose lets both hands reach (or open, or lift)
  kNoContact,        ///< a hand, closing, found no face where the map had it
  kObjectSlipped,    ///< gripped and lifted, but not held in the carry (set down, arms stowed)
  /// Gripped, but the lift is not proven (the hands did not rise, bear no weight, or slip):
  /// the object set down, the arms stowed.
  kNotLifted,
  /// The hands could not raise it, their joints at their effort limits: set down, stowed.
  kTooHeavy,
  kRobotStopped,  ///< the robot stopped (an emergency stop, or its controller's watchdog)
  kLinkLost,      ///< the link to the robot's controller was lost
  kAborted,       ///< the operator aborted the mission (the arms stowed)
  /// The camera gave no frame (none within its timeout, its stream closed) or one of the
  /// wrong size: the robot is not moved again, the arms are stowed.
  kCameraLost,
  kError,    ///< something failed half-way (the message says what): a bug, or the robot
  kCarried,  ///< gripped, lifted and carried: the mission's success
};
std::string to_string(MissionState state);
/// The state named `name` (as to_string gives it); false for no state of that name.
bool MissionStateFromString(const std::string& name, MissionState* state);

struct ViewRecord {
  /// "O", "P", "Q"; "F1", "F2"... further views; "G1", "G2"... from the pre-grip pose
  std::string name;
  Pose2 pose_believed;                 ///< odometry when it was taken, in W (after corrections)
  Pose2 pose_odometry;                 ///< the same before this view's own correction
  mapping::PoseCorrection correction;  ///< what registration to the map changed
  sensor::DepthImage depth;
  perception::PlaneDetection detection;
  std::vector<perception::WorldPlane> planes;  ///< in the believed world
};

struct MissionReport {
  MissionState state = MissionState::kNoObjectInView;
  std::string message;
  std::vector<PhaseRecord> phases;
  std::vector<ViewRecord> views;
  perception::ObjectEstimate first_estimate;  ///< from O alone (drives the view planning)
  perception::ObjectEstimate fused_estimate;  ///< from the fused planes
  planning::ObservationPlan observation;
  std::vector<perception::WorldPlane> fused_planes;
  std::vector<planning::GripFace> grip_faces;
  planning::GripPlan grip;
  planning::GripMotion motion;
  planning::PreGripView pregrip;  ///< the pre-grip pose planned (not ok: none was used)
  /// The further views planned, in order (the last not ok when one was wanted and none found).
  std::vector<planning::FurtherView> further_views;
  perception::FootprintBound footprint;  ///< from the fused views the grip was planned on
  GripOutcome manipulation;              ///< what the grip controller sensed
  bool arms_stowed = false;   ///< the arms ended stowed, as measured (every failure but a stop)
  Pose2 final_pose_believed;  ///< where it ended, as odometry and the corrections believe
  /// Where it believed it stood on arriving at the grip pose R (before the grip and carry).
  Pose2 grip_pose_believed;
  double compute_ms = 0.0;  ///< perception, fusion and planning, not the robot's motion
};

/// The object's faces (`faces`, indices into `planes`: ObjectEstimate::faces) as the grip
/// planner takes them, each named by its index.
std::vector<planning::GripFace> GripFacesOf(const std::vector<perception::WorldPlane>& planes,
                                            const std::vector<int>& faces);
/// The same faces as the view planners take them, each by its measured ends where it has them
/// (its outline reaches past them along the floor crease), its top and bottom.
std::vector<planning::FaceOutline> FaceOutlinesByTheirEnds(
    const std::vector<perception::WorldPlane>& planes, const std::vector<int>& faces);

/// The method of the paper (Sections 3-6) as one run: observe at O; estimate the object;
/// plan P and Q; move to each and observe (O-P-Q or O-Q-P); fuse the planes of the three
/// views in the (believed) world frame; estimate the object again; plan the grip from the
/// fused object faces; move to R; plan the arms' motion; grip, lift and carry. Every failure
/// stows the arms and ends in its named state.
MissionReport RunMission(Robot* robot, const kinematics::RobotModel& model,
                         const sensor::PinholeCamera& camera, double depth_scale_m,
                         const MissionConfig& config);

}  // namespace planegrip::mission
