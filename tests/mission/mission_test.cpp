#include "planegrip/mission/mission.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "planegrip/core/polygon.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/sim/sim_robot.hpp"
#include "support/load_sag.hpp"

namespace planegrip::mission {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The simulated robot, with every call the mission makes written down: "observe", "move",
// and "arms" for each run of joint commands and control cycles.
class RecordingRobot : public Robot {
 public:
  explicit RecordingRobot(sim::SimRobot* robot) : robot_(robot) {}
  sensor::DepthImage Observe() override {
    calls.push_back("observe");
    return robot_->Observe();
  }
  Pose2 MoveTo(const Pose2& target) override {
    calls.push_back("move");
    targets.push_back(target);
    return robot_->MoveTo(target);
  }
  Pose2 Odometry() const override { return robot_->Odometry(); }
  void SetBaseVelocity(double forward_m_s, double yaw_rate_rad_s) override {
    Arms();
    robot_->SetBaseVelocity(forward_m_s, yaw_rate_rad_s);
  }
  bool SetArmTargets(const kinematics::ArmPosture& q) override {
    Arms();
    return robot_->SetArmTargets(q);
  }
  ArmState ReadArms() const override { return robot_->ReadArms(); }
  double ControlPeriod() const override { return robot_->ControlPeriod(); }
  bool Cycle() override {
    Arms();
    ++cycles;
    return robot_->Cycle();
  }
  void EmergencyStop() override {
    calls.push_back("stop");
    robot_->EmergencyStop();
  }

  std::vector<std::string> calls;
  std::vector<Pose2> targets;
  int cycles = 0;

 private:
  void Arms() {
    if (calls.empty() || calls.back() != "arms") calls.push_back("arms");
  }
  sim::SimRobot* robot_;
};

struct Outcome {
  MissionReport report;
  Pose2 final_truth;
  std::vector<Pose2> observed_from;
  std::vector<std::string> calls;
  std::vector<Pose2> targets;
  sim::PhysicsResult physics;
};

kinematics::RobotModel Model() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

// The default slip times k (trials --slip-scale k).
sim::SlipConfig Slip(double k) { return sim::ScaledSlip(sim::SlipConfig{}, k); }

Outcome RunScene(const sim::Scene& scene, const MissionConfig& config = {},
                 const sim::SlipConfig& slip = {}) {
  const kinematics::RobotModel model = Model();
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  sim::SimRobot robot(scene, model, camera, sim::TofNoiseConfig{}, slip);
  RecordingRobot recording(&robot);
  Outcome run;
  run.report = RunMission(&recording, model, camera, 0.001, config);
  run.final_truth = robot.truth_after_move();
  run.observed_from = robot.observed_from();
  run.calls = recording.calls;
  run.targets = recording.targets;
  run.physics = robot.physics();
  return run;
}

using Calls = std::vector<std::string>;
// O, P, Q, the pre-grip view G1, then R and the arms.
const Calls kToTheGrip = {"observe", "move",    "observe", "move", "observe",
                          "move",    "observe", "move",    "arms"};
// The arms never move: they were stowed all along.
const Calls kFusedButNoGrip = {"observe", "move", "observe", "move", "observe"};

TEST(RunMission, ThePaperSceneGripsLiftsAndCarriesTheBox) {
  sim::Scene scene;  // the paper's box and start
  scene.seed = 1;
  const Outcome run = RunScene(scene);
  const MissionReport& r = run.report;
  ASSERT_EQ(r.state, MissionState::kCarried) << r.message;
  EXPECT_EQ(run.calls, kToTheGrip);
  EXPECT_TRUE(r.manipulation.lifted);
  EXPECT_TRUE(r.manipulation.carried);
  EXPECT_FALSE(r.arms_stowed);  // holding the box
  // The hands rise by the lift, the box with them less what its weight bends the servos
  // (tests/support/load_sag.hpp; 1 mm for what that estimate leaves out, as in
  // GripPhysics.AHeldBoxStaysHeldOverTheCarry), and it stays there over the carry.
  const double sag = testing::LoadSag(Model(), r.motion, scene.object.mass_kg);
  EXPECT_NEAR(run.physics.clearance_after_lift_m, r.motion.lift_m - sag, 0.001);
  EXPECT_NEAR(run.physics.min_clearance_carry_m, run.physics.clearance_after_lift_m, 0.001);
  EXPECT_NEAR(run.physics.carried_m, 1.0, 1e-3);
  ASSERT_EQ(r.views.size(), 4u);
  EXPECT_EQ(r.views[1].name, "P");
  EXPECT_EQ(r.views[3].name, "G1");
  // The first view's estimate drives P and Q (paper: 260.1 x 148.0 mm of 270 x 150).
  EXPECT_NEAR(r.first_estimate.width_m, 0.270, 0.020);
  EXPECT_NEAR(r.first_estimate.height_m, 0.150, 0.010);
  EXPECT_NEAR(r.observation.right.yaw_rad, 45 * kDeg, 3 * kDeg);
  // The grip: the two side faces (normals along +-Y), from a pose near the X axis facing +X.
  ASSERT_EQ(r.grip.status, planning::GripStatus::kOk);
  EXPECT_GT(std::abs(r.grip_faces[r.grip.face_left].normal_W.y()), 0.95);
  EXPECT_GT(std::abs(r.grip_faces[r.grip.face_right].normal_W.y()), 0.95);
  EXPECT_NEAR(r.grip.X_WR.position_m.y(), 0.0, 0.03);
  EXPECT_NEAR(r.grip.X_WR.yaw_rad, 0.0, 3 * kDeg);
  // Where the robot really ended, after three moves of slip: within a few centimetres.
  EXPECT_LT((run.final_truth.position_m - r.grip.X_WR.position_m).norm(), 0.05);
  EXPECT_GT(r.compute_ms, 0.0);
}

TEST(RunMission, RegisteringPlanesToTheMapReducesThePoseError) {
  // The same seeds (the same slip) with and without plane registration: where the robot
  // believes it stands at R against where it really is.
  MissionConfig odometry_only;
  odometry_only.correct_poses = false;
  double with = 0.0, without = 0.0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    sim::Scene scene;
    scene.seed = seed;
    const Outcome corrected = RunScene(scene), raw = RunScene(scene, odometry_only);
    ASSERT_EQ(corrected.report.state, MissionState::kCarried);
    ASSERT_EQ(raw.report.state, MissionState::kCarried);
    with +=
        (corrected.report.final_pose_believed.position_m - corrected.final_truth.position_m).norm();
    without += (raw.report.final_pose_believed.position_m - raw.final_truth.position_m).norm();
    EXPECT_TRUE(corrected.report.views[1].correction.valid);
  }
  EXPECT_LT(with, 0.8 * without);
}

sim::Scene Shipped(const std::string& name) {
  return io::LoadScene(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/" + name + ".yaml");
}

TEST(RunMission, TheShippedScenesAreCarriedOrTheTooWideBoxRefused) {
  for (const char* name : {"rotated_box", "offset_box", "wide_box", "hex_prism", "wedge",
                           "pentagon_prism", "heptagon_prism", "octagon_prism", "irregular_prism",
                           "low_friction_box", "slanted_prism", "turned_box", "decagon_prism"}) {
    const sim::Scene scene = Shipped(name);
    const io::SceneSettings settings = io::LoadSceneSettings(std::string(PLANEGRIP_SOURCE_DIR) +
                                                             "/config/scenes/" + name + ".yaml");
    const Outcome run = RunScene(scene, settings.mission);
    EXPECT_EQ(run.report.state, MissionState::kCarried) << name << ": " << run.report.message;
  }
  // The triangle: every pair's squeeze line leans 30 deg off the sides' normals, outside the
  // cones of 18.4 deg. It is refused, after looking round for a partner side.
  const Outcome triangle = RunScene(Shipped("triangle_prism"));
  EXPECT_EQ(triangle.report.state, MissionState::kNoGrippablePair) << triangle.report.message;
  EXPECT_EQ(triangle.report.grip.status, planning::GripStatus::kOutsideFrictionCones);
  ASSERT_FALSE(triangle.report.grip.pairs.empty());
  for (const planning::PairQuality& pair : triangle.report.grip.pairs) {
    EXPECT_FALSE(pair.friction.holds);
    EXPECT_NEAR(pair.friction.deviation_rad, 30 * kDeg, 2 * kDeg);
  }
  EXPECT_EQ(std::count(triangle.calls.begin(), triangle.calls.end(), "arms"), 0);
  EXPECT_TRUE(triangle.report.arms_stowed);
  // The too-wide box: its sides are too far apart; the front's partner, the back, is looked
  // for from further views, and no pose reaches front and back. Never a grip attempt.
  MissionConfig three_views;
  three_views.further.max_views = 0;
  const Outcome too_wide = RunScene(Shipped("too_wide_box"), three_views);
  EXPECT_EQ(too_wide.report.state, MissionState::kNoGrippablePair);
  EXPECT_EQ(too_wide.calls, kFusedButNoGrip);  // the arms stay stowed
  EXPECT_TRUE(too_wide.report.arms_stowed);
  EXPECT_EQ(too_wide.report.grip.status, planning::GripStatus::kTooWide);
  EXPECT_TRUE(too_wide.report.grip.candidates.empty());
  // Two seeds (from `trials --seed 1`) where the front face came out in two coplanar pieces,
  // which a planner once took for a pair; and more seeds: never a grip attempt.
  for (unsigned seed : {2967378388u, 201519891u, 1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
    sim::Scene scene = Shipped("too_wide_box");
    scene.seed = seed;
    const Outcome run = RunScene(scene);
    EXPECT_TRUE(run.report.state == MissionState::kNoGrippablePair ||
                run.report.state == MissionState::kGripUnreachable)
        << seed << ": " << to_string(run.report.state);
    EXPECT_EQ(std::count(run.calls.begin(), run.calls.end(), "arms"), 0) << seed;
    EXPECT_TRUE(run.report.arms_stowed) << seed;
    EXPECT_FALSE(run.physics.carried) << seed;
  }
}

TEST(RunMission, ADecagonSideSeenMergedWithItsNeighbourIsCutApartAndGrippedAcrossParallelSides) {
  // The four false carries of a 100-run series (`trials --seed 1`, runs 30, 31, 65, 86) with
  // the crease split at 1.0 sigma: a side view kept a side and its neighbour as one plane
  // (RMS 0.96 sigma), whose normal lay 9 deg off the side's; the planner took it and the far
  // side for a wedge (margin 9 to 15 deg of 18.4), the squeeze line crossed two sides that are
  // not opposite, and the prism tipped 9 deg in the hands, a corner down to 30 mm. Cut apart,
  // every side has its true partner: the pair chosen is parallel (within the planner's
  // tolerance; the wedges' normals were 16 to 20 deg apart) and the prism stays upright.
  const sim::Scene shipped = Shipped("decagon_prism");
  const io::SceneSettings settings = io::LoadSceneSettings(std::string(PLANEGRIP_SOURCE_DIR) +
                                                           "/config/scenes/decagon_prism.yaml");
  const double full_margin =
      std::atan(settings.mission.grip.friction / settings.mission.grip.friction_safety);
  for (const unsigned seed : {3711049982u, 1967839966u, 877322897u, 2118921325u}) {
    sim::Scene scene = shipped;
    scene.seed = seed;
    const Outcome run = RunScene(scene, settings.mission);
    ASSERT_EQ(run.report.state, MissionState::kCarried) << seed << ": " << run.report.message;
    EXPECT_TRUE(run.physics.carried) << seed << ": " << run.physics.failure;
    EXPECT_LT(run.physics.max_tilt_rad, 3.0 * kDeg) << seed;
    const planning::GripFace& left = run.report.grip_faces[run.report.grip.face_left];
    const planning::GripFace& right = run.report.grip_faces[run.report.grip.face_right];
    EXPECT_LT(left.normal_W.normalized().dot(right.normal_W.normalized()),
              -std::cos(settings.mission.grip.parallel_tolerance_rad))
        << seed;
    EXPECT_GT(run.report.grip.friction.margin_rad, full_margin - 5.0 * kDeg) << seed;
  }
}

TEST(RunMission, ADecagonSeenAcrossTwoCreasesIsCutTwiceAndHeldUpright) {
  // A 10-gon of 0.8 kg whose pads' friction (0.45) is below the belief (0.6), told 0.4 kg
  // (a scene of session 18's, run 1 of `trials --seed 1`): a view kept three sides as two
  // planes, one cut short of the third; its pair sat off the centre of mass and the prism
  // pitched 21 deg with an edge on the floor, dragged 1 m while called carried. Each part of
  // a cut is tried again: cut twice, it is held upright.
  sim::Scene scene;
  scene.object.shape = sim::ObjectShape::kPrism;
  scene.object.sides = 10;
  scene.object.circumradius_m = 0.125;
  scene.object.height_m = 0.14;
  scene.object.X_WO = {{0.60, 0.02}, 5.0 * kDeg};
  scene.object.mass_kg = 0.8;
  scene.object.friction = 0.45;
  scene.seed = 2882921735u;
  MissionConfig config;
  config.grip.friction = 0.6;
  config.grip.believed_mass_kg = 0.4;
  const Outcome run = RunScene(scene, config);
  ASSERT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried) << run.physics.failure;
  EXPECT_LT(run.physics.max_tilt_rad, 5.0 * kDeg);
}

TEST(RunMission, RegularPrismsAtOtherYawsAndOffsetsAreCarriedOrRefused) {
  // Beside the shipped scenes' poses: 33 deg off the axis and 50 mm to the right.
  for (const int sides : {3, 5, 7, 8}) {
    sim::Scene scene;
    scene.object.shape = sim::ObjectShape::kPrism;
    scene.object.sides = sides;
    scene.object.circumradius_m = 0.13;
    scene.object.X_WO = {{0.58, -0.05}, 33.0 * kDeg};
    scene.object.friction = 0.8;
    scene.seed = 3;
    MissionConfig config;
    config.grip.friction = 0.6;  // the pentagon needs it (as its shipped scene says)
    const Outcome run = RunScene(scene, config);
    if (sides == 3) {  // 30 deg off the normals, outside cones of 21.8 deg
      EXPECT_EQ(run.report.state, MissionState::kNoGrippablePair) << run.report.message;
      EXPECT_EQ(std::count(run.calls.begin(), run.calls.end(), "arms"), 0);
    } else {
      EXPECT_EQ(run.report.state, MissionState::kCarried) << sides << ": " << run.report.message;
      EXPECT_TRUE(run.physics.carried) << sides;
    }
  }
}

TEST(RunMission, AWideBoxFrontSplitInPiecesRegistersByItsTrueEnd) {
  // The wide box (`trials --seed 1`, its run 90): from the pre-grip view G1 the detector
  // split the front's right end off as a plane of its own, 7.7 deg off. The front, ending
  // where that piece began, 28 mm short of its corner, registered by that lone edge and
  // moved the believed pose 50 mm along the face (odometry was 2.4 mm off), and the left hand
  // found no face. Its end followed over the piece, the correction is that of the map's end.
  sim::Scene scene = Shipped("wide_box");
  scene.seed = 2445673268u;
  const Outcome run = RunScene(scene);
  ASSERT_GE(run.report.views.size(), 4u);
  const ViewRecord& g1 = run.report.views[3];
  ASSERT_EQ(g1.name, "G1");
  ASSERT_TRUE(g1.correction.valid);
  EXPECT_EQ(g1.correction.edges, 1);
  EXPECT_LT((g1.pose_believed.position_m - g1.pose_odometry.position_m).norm(), 0.03);
  EXPECT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried) << run.physics.failure;
}

TEST(RunMission, AHeptagonSeenHigherOnOneSideIsGrippedLevelAndRisesLevel) {
  // A heptagonal prism square to the robot (`trials --seed 1`, its run 7): the views saw one
  // gripped side only from about 70 mm up, so the seen centres are 40 mm apart in height. Both
  // pads, turned flat on their sides, grip at one height; at the seen centres the squeeze line
  // climbed and the prism turned in the hands as they rose, its corner left on the floor.
  sim::Scene scene;
  scene.object.shape = sim::ObjectShape::kPrism;
  scene.object.sides = 7;
  scene.object.circumradius_m = 0.13;
  scene.object.X_WO = {{0.60, 0.0}, 0.0};
  scene.object.mass_kg = 0.4;
  scene.object.friction = 0.6;
  scene.seed = 1577382368u;
  const Outcome run = RunScene(scene);
  ASSERT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  const planning::GripPlan& plan = run.report.grip;
  const double seen_left = run.report.grip_faces[plan.face_left].centre_W.z();
  const double seen_right = run.report.grip_faces[plan.face_right].centre_W.z();
  EXPECT_GT(std::abs(seen_left - seen_right), 0.02);
  // Not parallel (a heptagon's sides lean 12.9 deg off the line; seen, at least half the
  // planner's parallel tolerance): the pads turned flat.
  EXPECT_GT(plan.friction.deviation_rad, 5 * kDeg);
  const kinematics::RobotModel model = Model();
  const double z_left =
      kinematics::ForwardKinematics(model.legs[model.left_hand], plan.q_left).translation().z();
  const double z_right =
      kinematics::ForwardKinematics(model.legs[model.right_hand], plan.q_right).translation().z();
  EXPECT_NEAR(z_left, z_right, 1e-6);
  EXPECT_TRUE(run.physics.carried) << run.physics.failure;
  // Lifted whole: its lowest point near the lift (60 mm, less the servos' sag), not a corner
  // left on the floor.
  EXPECT_GT(run.physics.clearance_after_lift_m, 0.045);
}

TEST(RunMission, AnOctagonWhoseThreeViewsShowNoPairIsCarriedAfterAFurtherView) {
  // A regular octagonal prism 7 deg off the robot's axis: O, P and Q see its front faces and
  // its right side, whose partners all face away (seed from `trials --seed 1`, its run 0).
  sim::Scene scene;
  scene.object.shape = sim::ObjectShape::kPrism;
  scene.object.sides = 8;
  scene.object.circumradius_m = 0.13;
  scene.object.X_WO = {{0.60, 0.0}, 7.0 * kDeg};
  scene.seed = 174003225u;
  // Without the detector's crease split (with it, this seed's views cut a merged pair of
  // faces apart and find a pair at once; the octagon's series is 20 of 20 either way).
  MissionConfig config;
  config.detector.split_creases = false;
  MissionConfig three_views = config;
  three_views.further.max_views = 0;
  const Outcome before = RunScene(scene, three_views);
  EXPECT_EQ(before.report.state, MissionState::kNoGrippablePair) << before.report.message;
  EXPECT_EQ(before.report.grip.status, planning::GripStatus::kOutsideFrictionCones);
  EXPECT_EQ(before.calls, kFusedButNoGrip);

  const Outcome run = RunScene(scene, config);
  ASSERT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried);
  ASSERT_EQ(run.report.further_views.size(), 1u);
  const planning::FurtherView& f = run.report.further_views[0];
  ASSERT_TRUE(f.ok);
  // It looked for the partner of the face whose normal is at -105.5 deg: the side at 74.5.
  EXPECT_NEAR(std::atan2(f.looks_along_W.y(), f.looks_along_W.x()), 74.5 * kDeg, 3 * kDeg);
  ASSERT_GE(run.report.views.size(), 4u);
  EXPECT_EQ(run.report.views[3].name, "F1");
  EXPECT_TRUE(run.report.views[3].correction.valid);  // registered to the map
  // The grip is on the parallel sides: the left one seen from F1 only.
  EXPECT_NEAR(run.report.grip.friction.deviation_rad, 0.0, 2 * kDeg);
  // The footprint's bound held the octagon whole.
  for (const auto& corner : sim::ObjectFootprint(scene.object)) {
    EXPECT_EQ(DistanceToPolygon(run.report.footprint.bound_W, corner), 0.0) << corner.transpose();
  }
}

TEST(RunMission, ABoxTooWideToGripEndsWithoutAGripPose) {
  // 700 mm wide: wider than the view from O (which sees about 370 mm of it), so P and Q do
  // not show its sides, and wider than the hands' span anyway. Either way: no grip attempt.
  sim::Scene scene;
  scene.object.size_m.y() = 0.70;
  const Outcome run = RunScene(scene);
  EXPECT_TRUE(run.report.state == MissionState::kNoGrippablePair ||
              run.report.state == MissionState::kGripUnreachable)
      << to_string(run.report.state) << ": " << run.report.message;
  EXPECT_EQ(std::count(run.calls.begin(), run.calls.end(), "arms"), 0);
  EXPECT_TRUE(run.report.arms_stowed);
}

TEST(RunMission, NoObjectInViewIsANamedEndWithTheArmsStowed) {
  sim::Scene scene;
  scene.object.X_WO.position_m = {8.0, 0.0};  // beyond the sensor's range
  const Outcome run = RunScene(scene);
  EXPECT_EQ(run.report.state, MissionState::kNoObjectInView);
  EXPECT_EQ(run.report.views.size(), 1u);
  EXPECT_EQ(run.calls, (Calls{"observe"}));
  EXPECT_TRUE(run.report.arms_stowed);
}

TEST(RunMission, AnObjectWhoseTopTheSensorNeverSeesIsNotPlannedFor) {
  // A sensor whose whole view points down (17 deg high, pitched 10 deg down) and a box
  // taller than the sensor: no distance shows its top (Eq. 4).
  sim::Scene scene;
  scene.object.size_m.z() = 0.25;
  MissionConfig config;
  config.observation.vertical_fov_rad = 0.3;
  const Outcome run = RunScene(scene, config);
  EXPECT_EQ(run.report.state, MissionState::kViewsNotPlanned)
      << to_string(run.report.state) << ": " << run.report.message;
  EXPECT_EQ(run.calls, (Calls{"observe"}));
  EXPECT_TRUE(run.report.arms_stowed);
}

TEST(RunMission, ANarrowBoxTheHandsCannotReachIsUnreachable) {
  sim::Scene scene;
  scene.object.size_m = {0.30, 0.12, 0.15};  // the hands cannot swing in to 120 mm
  MissionConfig three_views;
  three_views.further.max_views = 0;
  const Outcome run = RunScene(scene, three_views);
  EXPECT_EQ(run.report.state, MissionState::kGripUnreachable)
      << to_string(run.report.state) << ": " << run.report.message;
  EXPECT_EQ(run.calls, kFusedButNoGrip);
  EXPECT_TRUE(run.report.arms_stowed);
}

TEST(RunMission, ANarrowBoxWhoseSidesAreOutOfReachIsGrippedByItsEnds) {
  // The same box with further views: the side pair out of reach, it looks round for the
  // front's partner, the back (300 mm behind it), and grips the box by its ends.
  sim::Scene scene;
  scene.object.size_m = {0.30, 0.12, 0.15};
  const Outcome run = RunScene(scene);
  ASSERT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried);
  ASSERT_FALSE(run.report.further_views.empty());
  EXPECT_GT(run.report.further_views[0].looks_along_W.x(), 0.9);  // the back, outward +X
  const planning::GripFace& left = run.report.grip_faces[run.report.grip.face_left];
  EXPECT_GT(std::abs(left.normal_W.x()), 0.99);  // a pad on an end, not a side
}

TEST(RunMission, ABoxTurned40DegLooksOnPastAnUnreachablePairForOneItCanGrip) {
  // The paper's box turned 40 deg (seed from `trials --seed 1`, its run 0): O, P and Q see
  // the 270 mm face towards P and the 205 mm face towards Q; F1 finds the first one's
  // partner, a pair 205 mm apart whose grip would reach 135 mm along its faces (out of
  // reach); F2 finds the second one's, the paper's own pair turned, and it is carried.
  sim::Scene scene;
  scene.object.X_WO = {{0.5725, 0.0}, 40.0 * kDeg};
  scene.seed = 174003225u;
  const Outcome run = RunScene(scene);
  ASSERT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried);
  ASSERT_EQ(run.report.further_views.size(), 2u);
  std::vector<std::string> grips;
  for (const PhaseRecord& phase : run.report.phases) {
    if (phase.name == "plan grip") grips.push_back(phase.note);
  }
  EXPECT_EQ(grips, (std::vector<std::string>{"no_parallel_pair", "no_feasible_pose", "ok"}));
  // F2 looked at the side of the box's -Y face (normal at -50 deg) and the hands squeeze
  // across the box's Y: the pads' faces 270 mm apart, their normals along the box's Y.
  const Eigen::Vector2d side = run.report.further_views[1].looks_along_W;
  EXPECT_NEAR(std::atan2(side.y(), side.x()), -50.0 * kDeg, 5.0 * kDeg);
  const planning::GripFace& left = run.report.grip_faces[run.report.grip.face_left];
  EXPECT_NEAR(std::abs(left.normal_W.head<2>().normalized().dot(
                  Eigen::Vector2d(std::cos(130.0 * kDeg), std::sin(130.0 * kDeg)))),
              1.0, 0.01);
}

TEST(RunMission, ABoxTooHeavyForTheSqueezeSlipsAndTheArmsAreStowed) {
  sim::Scene scene;
  scene.object.mass_kg = 3.0;  // 29 N against 2 x 0.6 x 15 N of friction
  const Outcome run = RunScene(scene);
  EXPECT_EQ(run.report.state, MissionState::kNotLifted) << run.report.message;
  EXPECT_EQ(to_string(run.report.state), "not_lifted");
  EXPECT_EQ(run.calls, kToTheGrip);  // the grip, and the arms' way back to stowed
  EXPECT_EQ(run.report.manipulation.failure, GripFailure::kNotLifted);
  EXPECT_FALSE(run.report.manipulation.lifted);
  EXPECT_FALSE(run.physics.lifted);  // the judge agrees
  EXPECT_NE(run.report.message.find("not lifted"), std::string::npos) << run.report.message;
  EXPECT_TRUE(run.report.arms_stowed);
}

// Issue 27's false carries, as the robot now answers them. A 1 kg box whose pads hold at
// 0.35 while the robot believes 0.6: gripped 19.5 mm ahead of its centre (the seen faces'
// centres) it pitched in the hands onto an edge and was dragged, yet called carried; gripped
// through the seen footprint's centroid it is carried, and the judge agrees.
TEST(RunMission, ABoxTooHeavyForItsBeliefWhoseHandsSlidUpItsFacesIsNotLiftedNotDragged) {
  // 3 kg, the robot told 0.4 kg and friction 0.6 (the truth): 29 N against some 20 N of
  // friction. The pads slid up the faces, bearing 96 % of the friction limit, and the box
  // never left the floor; judged lifted, it was dragged 0.7 m until the load fell. Near the
  // limit (lift_friction_margin) the lift is not proven: set down, never carried.
  sim::Scene scene;
  scene.object.mass_kg = 3.0;
  scene.seed = 1;
  MissionConfig config;
  config.grip.friction = 0.6;
  config.grip.believed_mass_kg = 0.4;
  const Outcome run = RunScene(scene, config);
  EXPECT_EQ(run.report.state, MissionState::kNotLifted) << run.report.message;
  EXPECT_NE(run.report.message.find("near the limit of friction"), std::string::npos)
      << run.report.message;
  EXPECT_FALSE(run.physics.lifted);
  EXPECT_FALSE(run.physics.carry_started);  // the base never moved with the arms out
  EXPECT_TRUE(run.report.arms_stowed);
}

TEST(RunMission, ALowFrictionBoxGrippedThroughItsCentreIsTrulyCarried) {
  sim::Scene scene;
  scene.object.mass_kg = 1.0;
  scene.object.friction = 0.35;
  MissionConfig config;
  config.grip.friction = 0.6;
  config.grip.believed_mass_kg = 1.0;
  const Outcome run = RunScene(scene, config);
  EXPECT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  EXPECT_TRUE(run.physics.carried) << run.physics.failure;
  EXPECT_LT(run.report.grip.squeeze_line_offset_m, 0.001);
  EXPECT_NEAR(run.report.manipulation.measured_mass_kg, 1.0, 0.2);
  EXPECT_NE(run.report.manipulation.lift_judgement.find("hands rose"), std::string::npos);
  // The old grip, at the seen faces' centres, for comparison: its line passes well ahead of
  // the centre, and the box is not held (the robot's own checks do not see a pitch in the
  // hands: docs/simulation.md).
  config.grip_through_centre = false;
  const Outcome old = RunScene(scene, config);
  EXPECT_FALSE(old.physics.carried);
}

// An 8 kg box, the robot told its mass: the squeeze planned for it holds, but the servos sag
// (their joints at their effort limits) and the hands rise 20 mm of 60. Too heavy, said so,
// set down, the arms stowed; its mass measured.
TEST(RunMission, ABoxTooHeavyForTheArmsIsTooHeavyAndSetDown) {
  sim::Scene scene;
  scene.object.mass_kg = 8.0;
  MissionConfig config;
  config.grip.believed_mass_kg = 8.0;
  const Outcome run = RunScene(scene, config);
  EXPECT_EQ(run.report.state, MissionState::kTooHeavy) << run.report.message;
  EXPECT_EQ(to_string(run.report.state), "too_heavy");
  EXPECT_FALSE(run.physics.carried);
  EXPECT_NEAR(run.report.manipulation.measured_mass_kg, 8.0, 1.0);
  EXPECT_LT(run.report.manipulation.lift_rise_m[0], 0.5 * config.grip.lift_m);
  EXPECT_TRUE(run.report.arms_stowed);
  EXPECT_NE(run.report.message.find("too heavy"), std::string::npos) << run.report.message;
}

TEST(RunMission, BacksOffWhenTheFrontRunsOutOfTheFirstView) {
  // 100 mm to the left of the paper's box: from O the view holds only 220 mm of its front.
  sim::Scene scene;
  scene.object.X_WO.position_m.y() = 0.10;
  MissionConfig back_off;
  back_off.max_back_offs = 2;
  const Outcome run = RunScene(scene, back_off);
  EXPECT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  ASSERT_GE(run.calls.size(), 2u);
  EXPECT_EQ(run.calls[1], "move");  // backed off before planning the views
  ASSERT_FALSE(run.targets.empty());
  EXPECT_LT(run.targets[0].position_m.x(), -0.1);
  EXPECT_NEAR(run.report.first_estimate.width_m, 0.270, 0.015);  // the whole front, now
  // Without backing off (the default) the width is what the view held.
  EXPECT_LT(RunScene(scene).report.first_estimate.width_m, 0.240);
}

TEST(RunMission, TellsEachPhaseAsItEnds) {
  sim::Scene scene;
  scene.object.X_WO.position_m = {8.0, 0.0};  // a short mission: nothing in view
  MissionConfig config;
  std::vector<std::string> told;
  config.on_phase = [&](const PhaseRecord& phase) { told.push_back(phase.name); };
  const Outcome run = RunScene(scene, config);
  ASSERT_EQ(told.size(), run.report.phases.size());
  for (size_t i = 0; i < told.size(); ++i) EXPECT_EQ(told[i], run.report.phases[i].name);
  EXPECT_EQ(told.front(), "observe O");
}

TEST(RunMission, TheLeftViewFirstOrderVisitsQBeforeP) {
  sim::Scene scene;
  MissionConfig config;
  config.right_first = false;
  const Outcome run = RunScene(scene, config);
  EXPECT_EQ(run.report.state, MissionState::kCarried) << run.report.message;
  ASSERT_EQ(run.report.views.size(), 4u);
  EXPECT_EQ(run.report.views[1].name, "Q");
  EXPECT_EQ(run.report.views[2].name, "P");
  ASSERT_GE(run.targets.size(), 1u);
  EXPECT_GT(run.targets[0].position_m.y(), 0.3);  // Q is on the left (+Y)
}

// A failure the mission does not expect (here the robot's driver throwing on the way to P)
// still ends in a named state, with the message, the arms stowed and the views so far kept.
TEST(RunMission, AnUnexpectedFailureHalfWayIsTheErrorState) {
  class FailingRobot : public RecordingRobot {
   public:
    using RecordingRobot::RecordingRobot;
    Pose2 MoveTo(const Pose2& target) override {
      if (++moves == 2) throw std::runtime_error("driver fault: track controller not responding");
      return RecordingRobot::MoveTo(target);
    }
    int moves = 0;
  };
  sim::Scene scene;
  const kinematics::RobotModel model = Model();
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  sim::SimRobot sim(scene, model, camera, sim::TofNoiseConfig{}, sim::SlipConfig{});
  FailingRobot robot(&sim);
  const MissionReport r = RunMission(&robot, model, camera, 0.001, {});
  EXPECT_EQ(r.state, MissionState::kError);
  EXPECT_EQ(to_string(r.state), "error");
  EXPECT_NE(r.message.find("driver fault: track controller not responding"), std::string::npos)
      << r.message;
  EXPECT_TRUE(r.arms_stowed);
  EXPECT_EQ(r.views.size(), 2u);  // O and P were seen; the move to Q failed
}

// A camera that fails (no frame within its timeout, a closed stream: an empty image; or a
// frame of another size than the camera's) ends the mission in camera_lost, the arms stowed,
// the robot not moved again; never in an exception (which would leave no report).
TEST(RunMission, ACameraThatGivesNoFrameOrAWrongOneEndsInCameraLost) {
  class BrokenCamera : public RecordingRobot {
   public:
    BrokenCamera(sim::SimRobot* robot, int fail_at, bool wrong_size)
        : RecordingRobot(robot), fail_at_(fail_at), wrong_size_(wrong_size) {}
    sensor::DepthImage Observe() override {
      sensor::DepthImage image = RecordingRobot::Observe();
      if (++frames_ < fail_at_) return image;
      if (!wrong_size_) return {};
      image.width = 160, image.height = 120;
      image.data.assign(160 * 120, 1000);
      return image;
    }

   private:
    int fail_at_, frames_ = 0;
    bool wrong_size_;
  };
  const kinematics::RobotModel model = Model();
  const sensor::PinholeCamera camera = sensor::CameraFromFov(224, 171, 60 * kDeg, 45 * kDeg);
  for (const int fail_at : {1, 2}) {
    for (const bool wrong_size : {false, true}) {
      sim::SimRobot sim(sim::Scene{}, model, camera, sim::TofNoiseConfig{}, sim::SlipConfig{});
      BrokenCamera robot(&sim, fail_at, wrong_size);
      const MissionReport r = RunMission(&robot, model, camera, 0.001, {});
      EXPECT_EQ(r.state, MissionState::kCameraLost) << fail_at << wrong_size << ": " << r.message;
      EXPECT_EQ(to_string(r.state), "camera_lost");
      EXPECT_NE(r.message.find(wrong_size ? "160 x 120 frame, not 224 x 171" : "no frame"),
                std::string::npos)
          << r.message;
      EXPECT_TRUE(r.arms_stowed);
      EXPECT_EQ(static_cast<int>(r.views.size()), fail_at - 1);
      // Not moved after the camera failed: O's move to P is the only one when P's view fails.
      EXPECT_EQ(std::count(robot.calls.begin(), robot.calls.end(), "move"), fail_at - 1);
    }
  }
}

// The staged approach (issue 16): after planning R, the robot stops at the pre-grip pose G on
// R's heading behind it, looks, registers the view to the map and corrects the pose it
// believes, then drives the rest. At three times the default slip.
TEST(RunMission, LooksFromThePreGripPoseAndCorrectsBeforeTheLastMove) {
  sim::Scene scene;
  scene.seed = 504448451;  // TrialSeed(2, 0): 36 mm off at Q
  const Outcome run = RunScene(scene, {}, Slip(3.0));
  const MissionReport& r = run.report;
  ASSERT_EQ(r.state, MissionState::kCarried) << r.message;
  ASSERT_TRUE(r.pregrip.ok) << r.pregrip.message;
  ASSERT_GE(r.views.size(), 4u);
  // The robot went to G, looked from there, and only then to R.
  ASSERT_GE(run.targets.size(), 4u);
  const Pose2& G = r.pregrip.pose;
  const Pose2& R = r.grip.X_WR;
  EXPECT_EQ(run.calls[5], "move");
  EXPECT_EQ(run.calls[6], "observe");
  EXPECT_EQ(run.calls[run.calls.size() - 2], "move");
  EXPECT_EQ(run.calls.back(), "arms");
  EXPECT_LT((run.targets.back().position_m - R.position_m).norm(), 0.25);  // in odometry's frame
  // G lies on R's heading, behind it, facing the same way.
  const Eigen::Vector2d back = R.position_m - G.position_m;
  EXPECT_NEAR(back.dot(R.Heading()), r.pregrip.back_off_m, 1e-9);
  EXPECT_NEAR(back.dot(Eigen::Vector2d(-R.Heading().y(), R.Heading().x())), 0.0, 1e-9);
  EXPECT_GT(r.pregrip.back_off_m, 0.1);
  EXPECT_DOUBLE_EQ(G.yaw_rad, R.yaw_rad);
  // From G the front face is seen whole: the view's correction fixes both directions, by
  // the face and its edges (one at least: an edge four sigmas off the others is dropped), and
  // brings the believed pose nearer the truth.
  const ViewRecord& g1 = r.views[3];
  EXPECT_EQ(g1.name, "G1");
  ASSERT_TRUE(g1.correction.valid) << g1.correction.refusal;
  EXPECT_EQ(g1.correction.fixed_directions, 2);
  EXPECT_GE(g1.correction.edges, 1);
  const Pose2& truth = run.observed_from[3];
  const double before = (g1.pose_odometry.position_m - truth.position_m).norm();
  const double after = (g1.pose_believed.position_m - truth.position_m).norm();
  EXPECT_GT(before, 0.01);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(after, 0.01);
  // Hence R is reached: the last move, short and straight, adds little.
  EXPECT_LT((run.final_truth.position_m - R.position_m).norm(), 0.02);
  // Each correction is reported with its uncertainty.
  EXPECT_GT(g1.correction.shift_covariance.trace(), 0.0);
  EXPECT_GT(g1.correction.turn_std_rad, 0.0);
}

// A seeded mission at three times the default slip (trials --seed 2 --slip-scale 3, run 20)
// that ends in no_contact driving to R blind, as the paper does (the robot 45 mm from R, a
// hand finding no face), and is carried with the pre-grip view.
TEST(RunMission, AThreeTimesSlipMissionThatMissedTheFaceIsCarried) {
  sim::Scene scene;
  scene.seed = 4134441318u;  // TrialSeed(2, 20)
  const Outcome staged = RunScene(scene, {}, Slip(3.0));
  EXPECT_EQ(staged.report.state, MissionState::kCarried) << staged.report.message;
  EXPECT_LT((staged.report.final_pose_believed.position_m - staged.final_truth.position_m).norm(),
            0.02);
  MissionConfig blind;
  blind.pregrip.max_views = 0;
  const Outcome unstaged = RunScene(scene, blind, Slip(3.0));
  EXPECT_EQ(unstaged.report.state, MissionState::kNoContact) << unstaged.report.message;
  EXPECT_EQ(unstaged.report.views.size(), 3u);
}

// The pre-grip view is repeated while its correction is larger than the bound, at most
// max_views times; a bound no correction stays under repeats them all.
TEST(RunMission, LooksAgainFromThePreGripPoseWhileTheCorrectionIsLarge) {
  sim::Scene scene;
  scene.seed = 504448451;
  MissionConfig always;
  always.pregrip.max_views = 3;
  always.pregrip.repeat_above_m = 0.0;
  always.pregrip.repeat_above_rad = 0.0;
  const Outcome run = RunScene(scene, always, Slip(3.0));
  ASSERT_EQ(run.report.views.size(), 6u) << run.report.message;
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(run.report.views[2 + k].name, "G" + std::to_string(k));
  // Each look from the same G: the targets of moves 4 to 6 are one pose.
  ASSERT_GE(run.targets.size(), 6u);
  EXPECT_LT((run.targets[3].position_m - run.targets[4].position_m).norm(), 0.03);
  // The default bound (50 mm, 5 deg): one look was enough for this run.
  const Outcome once = RunScene(scene, {}, Slip(3.0));
  EXPECT_EQ(once.report.views.size(), 4u);
  const auto& g1 = once.report.views[3];
  EXPECT_LE((g1.pose_believed.position_m - g1.pose_odometry.position_m).norm(), 0.05);
}

// A wedge has no parallel faces: its sides lean 9.9 deg each off the squeeze line. Inside the
// friction cones the robot believes in (atan(0.5 / 1.5) = 18.4 deg) it is gripped, lifted
// and held over the carry; with the true friction below the cones' need (0.15: atan 0.15 =
// 8.5 deg) the planner that knows it refuses the pair, and one that believes the default
// fails, never carries.
TEST(RunMission, AWedgeIsHeldByFrictionInsideTheCones) {
  sim::Scene wedge = Shipped("wedge");
  const Outcome held = RunScene(wedge);
  ASSERT_EQ(held.report.state, MissionState::kCarried) << held.report.message;
  EXPECT_TRUE(held.physics.carried);
  EXPECT_LT(held.physics.max_slip_m, 0.01);  // held in the hands over the carry
  // The pair gripped is the two sides, leaning 9.9 deg: the margin is what the cones leave.
  const planning::FrictionGrip& f = held.report.grip.friction;
  ASSERT_TRUE(f.holds);
  EXPECT_NEAR(f.deviation_rad, std::atan(0.035 / 0.2), 1.5 * kDeg);
  EXPECT_NEAR(f.margin_rad, std::atan(0.5 / 1.5) - std::atan(0.035 / 0.2), 1.5 * kDeg);
  EXPECT_GT(held.report.motion.config.squeeze_force_n, f.squeeze_n);

  sim::Scene slippery = wedge;
  slippery.object.friction = 0.15;
  MissionConfig knows;
  knows.grip.friction = 0.15;
  knows.grip.friction_safety = 1.0;
  knows.further.max_views = 0;  // (further views would look for the back, the front's partner)
  const Outcome refused = RunScene(slippery, knows);
  EXPECT_EQ(refused.report.state, MissionState::kNoGrippablePair) << refused.report.message;
  EXPECT_EQ(refused.report.grip.status, planning::GripStatus::kOutsideFrictionCones);
  EXPECT_EQ(refused.calls, kFusedButNoGrip);  // never a grip attempt
  const Outcome believes = RunScene(slippery);
  EXPECT_NE(believes.report.state, MissionState::kCarried) << believes.report.message;
  EXPECT_FALSE(believes.physics.carried);
}

}  // namespace
}  // namespace planegrip::mission
