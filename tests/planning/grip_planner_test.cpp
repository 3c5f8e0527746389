#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/io/scene_loader.hpp"

#include <gtest/gtest.h>

#include <tuple>

#include <random>

#include "planegrip/io/robot_loader.hpp"
#include "planegrip/planning/grip_motion.hpp"
#include "planegrip/sim/scene.hpp"

namespace planegrip::planning {
namespace {

constexpr double kDeg = M_PI / 180.0;

kinematics::RobotModel Robot() {
  return io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                            "/config/robot/planegrip_quadruped.urdf");
}

std::vector<GripFace> Faces(const sim::ObjectSpec& object, const std::vector<std::string>& names) {
  std::vector<GripFace> faces;
  for (const sim::SceneFace& f : sim::ObjectFaces(object, Pose2{})) {
    for (const std::string& name : names) {
      if (f.name == name) faces.push_back(io::ToGripFace(f));
    }
  }
  return faces;
}

const Pose2 kQ{{0.15473, 0.45027}, -45 * kDeg};  // the paper's Q

TEST(PlanGrip, ReproducesSection61) {
  const sim::ObjectSpec box;  // the paper's box
  const std::vector<GripFace> faces = Faces(box, {"front", "left", "right"});
  ASSERT_EQ(faces.size(), 3u);
  const GripPlan dut = PlanGrip(faces, sim::ObjectFootprint(box), kQ, Robot(), {});
  ASSERT_EQ(dut.status, GripStatus::kOk) << dut.message;
  EXPECT_EQ(faces[dut.face_left].id, "left");
  EXPECT_EQ(faces[dut.face_right].id, "right");
  // The only pair: every candidate is of (left, right).
  for (const GripCandidate& c : dut.candidates) {
    EXPECT_TRUE((faces[c.face_left].id == "left" && faces[c.face_right].id == "right") ||
                (faces[c.face_left].id == "right" && faces[c.face_right].id == "left"));
  }
  EXPECT_NEAR(dut.X_WR.position_m.y(), 0.0, 1e-9);  // on the X axis
  EXPECT_NEAR(dut.X_WR.yaw_rad, 0.0, 1e-9);         // facing +X
  EXPECT_NEAR(dut.movement_m, 0.457, 0.010);        // paper: 457.2 mm from Q
  // Parallel faces: the whole friction cone is margin, atan(0.5 / 1.5) with the defaults,
  // and each hand holds half of the believed 0.5 kg by friction 1/3: 7.36 N.
  ASSERT_EQ(dut.pairs.size(), 1u);
  EXPECT_TRUE(dut.friction.holds);
  EXPECT_NEAR(dut.friction.margin_rad, std::atan(0.5 / 1.5), 1e-9);
  EXPECT_NEAR(dut.friction.squeeze_n, 0.5 * 0.5 * 9.81 * 3.0, 1e-9);
  EXPECT_LT(dut.X_WR.position_m.x() + 0.195, 0.470);  // the body clears the box
  // The pose it picks is the feasible one nearest to Q (Section 3.1: minimum movement), and
  // further feasible poses lie along f (the paper shows R1..R4).
  int feasible = 0;
  for (const GripCandidate& c : dut.candidates) {
    if (!c.feasible) continue;
    ++feasible;
    EXPECT_GE(c.movement_m, dut.movement_m - 1e-12);
    EXPECT_NEAR(c.X_WR.position_m.y(), 0.0, 1e-9);
  }
  EXPECT_GE(feasible, 4);
  EXPECT_NEAR(dut.movement_m, (dut.X_WR.position_m - kQ.position_m).norm(), 1e-9);
  // The stance: both tips on the side faces' centres, (x, +-135, 75) mm in B with x the box
  // centre's distance ahead of R.
  const kinematics::RobotModel robot = Robot();
  const double ahead = 0.5725 - dut.X_WR.position_m.x();
  for (const auto& [leg, q, y] : {std::make_tuple(robot.left_hand, dut.q_left, 0.135),
                                  std::make_tuple(robot.right_hand, dut.q_right, -0.135)}) {
    const Eigen::Vector3d tip = kinematics::ForwardKinematics(robot.legs[leg], q).translation();
    EXPECT_NEAR(tip.x(), ahead, 1e-3);
    EXPECT_NEAR(tip.y(), y, 1e-3);
    EXPECT_NEAR(tip.z(), 0.075, 1e-3);
  }
}

TEST(PlanGrip, ResultsRotateAndMoveWithTheBox) {
  const kinematics::RobotModel robot = Robot();
  const sim::ObjectSpec box;
  const std::vector<GripFace> faces = Faces(box, {"front", "left", "right"});
  const GripPlan reference = PlanGrip(faces, sim::ObjectFootprint(box), kQ, robot, {});
  ASSERT_EQ(reference.status, GripStatus::kOk);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), offset(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose2 X{{offset(rng), offset(rng)}, angle(rng)};
    std::vector<GripFace> moved = faces;
    const Eigen::Matrix2d R = Rotation2(X.yaw_rad);
    for (GripFace& f : moved) {
      const auto move = [&](Eigen::Vector3d* p) {
        p->head<2>() = X * Eigen::Vector2d(p->head<2>());
      };
      move(&f.centre_W);
      for (auto& h : f.hull_W) move(&h);
      f.normal_W.head<2>() = R * f.normal_W.head<2>();
    }
    std::vector<Eigen::Vector2d> footprint;
    for (const auto& p : sim::ObjectFootprint(box)) footprint.push_back(X * p);
    const GripPlan dut = PlanGrip(moved, footprint, X * kQ, robot, {});
    ASSERT_EQ(dut.status, GripStatus::kOk);
    EXPECT_LT((dut.X_WR.position_m - X * reference.X_WR.position_m).norm(), 1e-6);
    EXPECT_NEAR(WrapAngle(dut.X_WR.yaw_rad - reference.X_WR.yaw_rad - X.yaw_rad), 0.0, 1e-6);
    EXPECT_NEAR(dut.movement_m, reference.movement_m, 1e-6);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(dut.q_left[j], reference.q_left[j], 1e-6);
  }
}

TEST(PlanGrip, GripsBoxesFrom60To520mmWide) {
  for (double width : {0.06, 0.18, 0.27, 0.50, 0.52}) {
    sim::ObjectSpec box;
    box.size_m.y() = width;
    const GripPlan dut = PlanGrip(Faces(box, {"front", "left", "right"}), sim::ObjectFootprint(box),
                                  Pose2{}, Robot(), {});
    EXPECT_EQ(dut.status, GripStatus::kOk) << width << " m: " << dut.message;
  }
}

TEST(PlanGrip, ABoxTheArmsCannotReachAroundIsOutsideTheEnvelope) {
  // 530 mm: within the hands' span (550 mm), but the arms (hips 520 mm apart, 195 mm up)
  // cannot come down outside its side faces without passing through its top corners or
  // leaving their reach (docs/robot.md).
  sim::ObjectSpec box;
  box.size_m.y() = 0.53;
  const GripPlan dut = PlanGrip(Faces(box, {"front", "left", "right"}), sim::ObjectFootprint(box),
                                Pose2{}, Robot(), {});
  EXPECT_EQ(dut.status, GripStatus::kNoFeasiblePose);
}

TEST(PlanGrip, ATooWideBoxIsAStatusNamingTheSpan) {
  sim::ObjectSpec box;
  box.size_m.y() = 0.60;
  const GripPlan dut = PlanGrip(Faces(box, {"front", "left", "right"}), sim::ObjectFootprint(box),
                                Pose2{}, Robot(), {});
  EXPECT_EQ(dut.status, GripStatus::kTooWide);
  ASSERT_FALSE(dut.pairs_rejected.empty());
  EXPECT_NE(dut.pairs_rejected.back().find("span"), std::string::npos);
  EXPECT_TRUE(dut.candidates.empty());  // never a grip attempt
}

TEST(PlanGrip, NoParallelPairAndHorizontalFacesLeftOut) {
  const sim::ObjectSpec box;
  const GripPlan front_left = PlanGrip(Faces(box, {"front", "left", "top"}),
                                       sim::ObjectFootprint(box), Pose2{}, Robot(), {});
  EXPECT_EQ(front_left.status, GripStatus::kNoParallelPair);
  bool top_left_out = false;
  for (const auto& why : front_left.pairs_rejected) {
    top_left_out = top_left_out || why.find("top is horizontal") != std::string::npos;
  }
  EXPECT_TRUE(top_left_out);
}

TEST(PlanGrip, TwoPiecesOfOneFaceAreNotAPair) {
  // A front face detected in two coplanar pieces (normals alike, centres 360 mm apart
  // across the face): parallel, within the span, but nothing between them to squeeze.
  sim::ObjectSpec wide;
  wide.size_m.y() = 0.65;
  std::vector<GripFace> faces = Faces(wide, {"front"});
  ASSERT_EQ(faces.size(), 1u);
  GripFace left = faces[0], right = faces[0];
  left.id = "front-a", right.id = "front-b";
  left.centre_W.y() += 0.18, right.centre_W.y() -= 0.18;
  const GripPlan dut = PlanGrip({left, right}, sim::ObjectFootprint(wide), Pose2{}, Robot(), {});
  EXPECT_EQ(dut.status, GripStatus::kNoParallelPair);
  EXPECT_TRUE(dut.candidates.empty());
  ASSERT_FALSE(dut.pairs_rejected.empty());
  EXPECT_NE(dut.pairs_rejected.back().find("one plane"), std::string::npos);
}

TEST(PlanGrip, ABoxTooLongForTheBodyToClearHasNoFeasiblePose) {
  sim::ObjectSpec long_box;
  long_box.size_m.x() = 0.9;  // side-face centres 450 mm in from the ends: out of reach
  const GripPlan dut = PlanGrip(Faces(long_box, {"left", "right"}), sim::ObjectFootprint(long_box),
                                Pose2{}, Robot(), {});
  EXPECT_EQ(dut.status, GripStatus::kNoFeasiblePose);
  bool overlap = false, reach = false;
  for (const auto& c : dut.candidates) {
    overlap = overlap || c.rejected_because.find("overlap") != std::string::npos;
    reach = reach || c.rejected_because.find("reach") != std::string::npos;
  }
  EXPECT_TRUE(overlap);
  EXPECT_TRUE(reach);
}

TEST(PlanGrip, HandsPointAlongABAndLandOnTheFaceCentres) {
  const kinematics::RobotModel robot = Robot();
  const sim::ObjectSpec box;
  const std::vector<GripFace> faces = Faces(box, {"left", "right"});
  const GripPlan dut = PlanGrip(faces, sim::ObjectFootprint(box), kQ, robot, {});
  ASSERT_EQ(dut.status, GripStatus::kOk);
  const Pose2 X_RW = dut.X_WR.Inverse();
  for (const auto& [leg, q, face] :
       {std::make_tuple(robot.left_hand, dut.q_left, dut.face_left),
        std::make_tuple(robot.right_hand, dut.q_right, dut.face_right)}) {
    const Eigen::Isometry3d X_RT = kinematics::ForwardKinematics(robot.legs[leg], q);
    const Eigen::Vector2d target = X_RW * faces[face].centre_W.head<2>();
    EXPECT_LT((X_RT.translation().head<2>() - target).norm(), 1e-9);
    EXPECT_NEAR(X_RT.translation().z(), faces[face].centre_W.z(), 1e-9);
    // Along AB: the hand points across the box, +-Y of the robot here.
    EXPECT_NEAR(std::abs(X_RT.linear().col(0).y()), 1.0, 1e-9);
  }
}

// Only the front 150 mm of each side face seen (their centres 27.5 mm ahead of the box's): with
// the centre of mass given, both pads go to where the squeeze line through it meets the faces
// (their pads still wholly on the seen outline), and the plan reports the line's distance
// from it; without, to the seen centres (issue 27: the weight's moment about a line ahead of
// the centre tipped objects in the hands).
TEST(PlanGrip, WithTheCentreOfMassGivenTheSqueezeLinePassesThroughIt) {
  const kinematics::RobotModel robot = Robot();
  const sim::ObjectSpec box;  // x in [0.47, 0.675]
  std::vector<GripFace> faces = Faces(box, {"left", "right"});
  for (GripFace& f : faces) {
    for (auto& h : f.hull_W) h.x() = std::min(h.x(), 0.62);
    f.centre_W.x() = 0.545;
    f.area_m2 = 0.15 * 0.15;
  }
  const auto tips = [&](const GripPlan& plan) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& [leg, q] : {std::make_pair(robot.left_hand, plan.q_left),
                                 std::make_pair(robot.right_hand, plan.q_right)}) {
      const Eigen::Vector3d t = kinematics::ForwardKinematics(robot.legs[leg], q).translation();
      const Eigen::Vector2d w = plan.X_WR * Eigen::Vector2d(t.x(), t.y());
      out.emplace_back(w.x(), w.y(), t.z());
    }
    return out;
  };
  const GripPlan seen = PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, robot, {});
  ASSERT_EQ(seen.status, GripStatus::kOk) << seen.message;
  for (const auto& t : tips(seen)) EXPECT_NEAR(t.x(), 0.545, 1e-6);
  EXPECT_TRUE(std::isnan(seen.squeeze_line_offset_m));
  GripPlannerConfig centred;
  centred.mass_centre_W = Eigen::Vector2d(0.5725, 0.0);
  const GripPlan dut = PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, robot, centred);
  ASSERT_EQ(dut.status, GripStatus::kOk) << dut.message;
  for (const auto& t : tips(dut)) EXPECT_NEAR(t.x(), 0.5725, 1e-6);
  EXPECT_NEAR(dut.squeeze_line_offset_m, 0.0, 1e-9);
  // A centre beyond where a pad fits on the seen outline (0.62 less the pad's half width): the
  // pads go part of the way, and the offset says how far the line passes.
  centred.mass_centre_W = Eigen::Vector2d(0.64, 0.0);
  const GripPlan partway = PlanGrip(faces, sim::ObjectFootprint(box), Pose2{}, robot, centred);
  ASSERT_EQ(partway.status, GripStatus::kOk) << partway.message;
  const double x = tips(partway)[0].x();
  EXPECT_GT(x, 0.545 + 1e-3);
  EXPECT_LT(x, 0.62);
  EXPECT_NEAR(partway.squeeze_line_offset_m, 0.64 - x, 1e-6);
}

TEST(PlanGrip, APairOutsideTheFrictionConesIsLeftOut) {
  // The paper box's side faces, one turned by 8 deg (parallel within the 10 deg tolerance):
  // the squeeze line leans 4 deg on each, and with friction 0.05 believed (cones of 2.9 deg)
  // it leaves them.
  const sim::ObjectSpec box;
  std::vector<GripFace> faces = Faces(box, {"left", "right"});
  ASSERT_EQ(faces.size(), 2u);
  const double turn = 8.0 * M_PI / 180.0;
  faces[0].normal_W = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * faces[0].normal_W;
  GripPlannerConfig slippery;
  slippery.friction = 0.05;
  slippery.friction_safety = 1.0;
  const GripPlan dut = PlanGrip(faces, sim::ObjectFootprint(box), kQ, Robot(), slippery);
  EXPECT_EQ(dut.status, GripStatus::kOutsideFrictionCones) << dut.message;
  EXPECT_EQ(to_string(dut.status), "outside_friction_cones");
  EXPECT_NE(dut.message.find("friction 0.05"), std::string::npos) << dut.message;
  ASSERT_EQ(dut.pairs.size(), 1u);
  EXPECT_FALSE(dut.pairs[0].friction.holds);
  EXPECT_NEAR(dut.pairs[0].friction.deviation_rad, 0.5 * turn, 1e-9);
  bool named = false;
  for (const std::string& why : dut.pairs_rejected)
    named |= why.find("friction cones") != std::string::npos;
  EXPECT_TRUE(named);
  // With the default belief (0.5, safety 1.5) the same pair holds.
  EXPECT_EQ(PlanGrip(faces, sim::ObjectFootprint(box), kQ, Robot(), {}).status, GripStatus::kOk);
}

// The upright faces of a prism over a convex footprint (counter-clockwise), `height` high.
std::vector<GripFace> PrismFaces(const std::vector<Eigen::Vector2d>& footprint, double height) {
  std::vector<GripFace> faces;
  for (size_t i = 0; i < footprint.size(); ++i) {
    const Eigen::Vector2d a = footprint[i], b = footprint[(i + 1) % footprint.size()];
    const Eigen::Vector2d n = Eigen::Vector2d(b.y() - a.y(), a.x() - b.x()).normalized();
    GripFace f;
    f.id = std::to_string(i);
    f.normal_W = {n.x(), n.y(), 0.0};
    f.centre_W = {0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()), 0.5 * height};
    f.hull_W = {
        {a.x(), a.y(), 0.0}, {b.x(), b.y(), 0.0}, {b.x(), b.y(), height}, {a.x(), a.y(), height}};
    f.area_m2 = (b - a).norm() * height;
    faces.push_back(f);
  }
  return faces;
}

sim::ObjectSpec Prism(int sides, double yaw_deg) {
  sim::ObjectSpec prism;
  prism.shape = sim::ObjectShape::kPrism;
  prism.sides = sides;
  prism.X_WO = {{0.60, 0.02}, yaw_deg * kDeg};
  return prism;
}

TEST(PlanGrip, ThePlanInScoreOrderIsTheExhaustiveOneFromFewerPoses) {
  for (const int sides : {4, 5, 7, 8, 16}) {
    const sim::ObjectSpec prism = Prism(sides, 7.0);
    const std::vector<Eigen::Vector2d> footprint = sim::ObjectFootprint(prism);
    const std::vector<GripFace> faces = PrismFaces(footprint, prism.height_m);
    for (const Pose2& from : {Pose2{}, kQ}) {
      const GripPlan all = PlanGrip(faces, footprint, from, Robot(), {});
      GripPlannerConfig by_score;
      by_score.evaluate_all = false;
      const GripPlan dut = PlanGrip(faces, footprint, from, Robot(), by_score);
      ASSERT_EQ(dut.status, all.status) << sides;
      if (all.status != GripStatus::kOk) continue;
      EXPECT_EQ(dut.face_left, all.face_left) << sides;
      EXPECT_EQ(dut.face_right, all.face_right) << sides;
      EXPECT_LT((dut.X_WR.position_m - all.X_WR.position_m).norm(), 1e-9) << sides;
      EXPECT_LT(dut.candidates.size(), all.candidates.size() / 2) << sides;
    }
  }
}

TEST(PlanGrip, OnFacesThatAreNotParallelThePadsLieFlatAndPushOnTheSqueezeLine) {
  // A heptagonal prism has no parallel sides: each hand is turned along its face's inward
  // normal, its pad flat on the face, and the motion pushes the two at each other along AB,
  // the line between the face centres, inside both friction cones; the tips on the face centres.
  const kinematics::RobotModel robot = Robot();
  const sim::ObjectSpec prism = Prism(7, 20.0);
  const std::vector<Eigen::Vector2d> footprint = sim::ObjectFootprint(prism);
  const std::vector<GripFace> faces = PrismFaces(footprint, prism.height_m);
  GripPlannerConfig config;
  const GripPlan dut = PlanGrip(faces, footprint, Pose2{}, robot, config);
  ASSERT_EQ(dut.status, GripStatus::kOk) << dut.message;
  EXPECT_GT(dut.friction.deviation_rad, 10 * kDeg);  // 12.9 deg: not parallel
  const Eigen::Vector3d a = faces[dut.face_left].centre_W, b = faces[dut.face_right].centre_W;
  const Eigen::Vector3d ab = Eigen::Vector3d(b.x() - a.x(), b.y() - a.y(), 0.0).normalized();
  const GripMotion motion = PlanGripMotion(dut, prism.height_m, robot, config, {});
  ASSERT_EQ(motion.status, GripMotionStatus::kOk) << motion.message;
  const Eigen::Matrix3d R_WR = ToIsometry3(dut.X_WR).linear();
  for (const auto& [leg, q, face, towards, push, yaw] :
       {std::make_tuple(robot.left_hand, dut.q_left, dut.face_left, ab, motion.push_left_B,
                        motion.yaw_left_rad),
        std::make_tuple(robot.right_hand, dut.q_right, dut.face_right, Eigen::Vector3d(-ab),
                        motion.push_right_B, motion.yaw_right_rad)}) {
    const Eigen::Isometry3d X_WT =
        ToIsometry3(dut.X_WR) * kinematics::ForwardKinematics(robot.legs[leg], q);
    EXPECT_LT((X_WT.translation() - faces[face].centre_W).norm(), 1e-9);
    EXPECT_NEAR(X_WT.linear().col(0).dot(-faces[face].normal_W), 1.0, 1e-9);  // flat
    EXPECT_NEAR((R_WR * push).dot(towards), 1.0, 1e-9);  // the push on the squeeze line
    const Eigen::Vector3d heading_W = R_WR * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    EXPECT_NEAR(heading_W.dot(-faces[face].normal_W), 1.0, 1e-9);  // held flat in the close
    // Inside the face's cone: the push leans on the face by the pair's deviation at most.
    EXPECT_GE(towards.dot(-faces[face].normal_W), std::cos(dut.friction.deviation_rad) - 1e-9);
  }
}

// Two faces of a wedge, each `length_m` long and leaning `lean_deg` off the line between their
// centres (0.24 m apart, at x = 0.6 m), 0.15 m high; the wedge's two ends left out.
std::vector<GripFace> WedgeSides(double length_m, double lean_deg,
                                 std::vector<Eigen::Vector2d>* footprint) {
  const double h = 0.5 * length_m, c = std::cos(lean_deg * kDeg), s = std::sin(lean_deg * kDeg);
  *footprint = {{0.6 - h * c, -0.12 - h * s},
                {0.6 + h * c, -0.12 + h * s},
                {0.6 + h * c, 0.12 - h * s},
                {0.6 - h * c, 0.12 + h * s}};
  const std::vector<GripFace> all = PrismFaces(*footprint, 0.15);
  return {all[0], all[2]};
}

bool Named(const GripPlan& plan, const std::string& words) {
  for (const std::string& why : plan.pairs_rejected) {
    if (why.find(words) != std::string::npos) return true;
  }
  return false;
}

TEST(PlanGrip, APadMustLieWhollyOnItsFace) {
  // A rigid pad 50 mm wide (the URDF's hand box), flat on its face, touches on whichever side
  // edge the face's last degree of normal error picks: both must land inside the outline.
  std::vector<Eigen::Vector2d> footprint;
  for (const double lean_deg : {6.0, 0.0}) {  // a wedge's sides, and parallel ones
    const GripPlan narrow =
        PlanGrip(WedgeSides(0.045, lean_deg, &footprint), footprint, Pose2{}, Robot(), {});
    EXPECT_EQ(narrow.status, GripStatus::kHandOffFace) << lean_deg << ": " << narrow.message;
    EXPECT_TRUE(Named(narrow, "pad would not land inside its face")) << lean_deg;
    // 55 mm: each edge 2.5 mm inside the side, the centre 27.5 mm.
    const GripPlan held =
        PlanGrip(WedgeSides(0.055, lean_deg, &footprint), footprint, Pose2{}, Robot(), {});
    EXPECT_EQ(held.status, GripStatus::kOk) << lean_deg << ": " << held.message;
  }
}

TEST(PlanGrip, BothHandsGripAtOneHeightNearestHalfTheTop) {
  std::vector<Eigen::Vector2d> footprint;
  const kinematics::RobotModel robot = Robot();
  const auto tip_z = [&](const GripPlan& plan, bool left) {
    return (ToIsometry3(plan.X_WR) *
            kinematics::ForwardKinematics(robot.legs[left ? robot.left_hand : robot.right_hand],
                                          left ? plan.q_left : plan.q_right))
        .translation()
        .z();
  };
  // One side seen only from 70 mm up (its centre at 110 mm), the other whole: both hands at
  // 80 mm, the nearest to 75 mm (half the top) with the pad's centre 10 mm inside the seen part.
  std::vector<GripFace> faces = WedgeSides(0.12, 6.0, &footprint);
  const auto seen_from = [](GripFace* face, double lo, double hi) {
    for (auto& h : face->hull_W) h.z() = h.z() > 0.0 ? hi : lo;
    face->centre_W.z() = 0.5 * (lo + hi);
  };
  seen_from(&faces[0], 0.07, 0.15);
  const GripPlan level = PlanGrip(faces, footprint, Pose2{}, robot, {});
  ASSERT_EQ(level.status, GripStatus::kOk) << level.message;
  EXPECT_NEAR(tip_z(level, true), 0.08, 1e-5);
  EXPECT_NEAR(tip_z(level, false), 0.08, 1e-5);
  // Seen at heights that share none: refused, not gripped on a climbing line.
  seen_from(&faces[1], 0.0, 0.05);
  const GripPlan none = PlanGrip(faces, footprint, Pose2{}, robot, {});
  EXPECT_EQ(none.status, GripStatus::kHandOffFace) << none.message;
  EXPECT_TRUE(Named(none, "no height at which both pads land inside their faces"));
}

TEST(PlanGrip, TheScoreWeighsAPairsMarginAgainstTheMovement) {
  // An irregular six-sided prism: its three pairs lean 3.2, 5.9 and 6.9 deg off their normals.
  std::vector<Eigen::Vector2d> footprint = {{0.073, 0.088},   {-0.082, 0.109}, {-0.133, 0.025},
                                            {-0.114, -0.074}, {0.031, -0.11},  {0.12, -0.022}};
  for (auto& p : footprint) p = Pose2{{0.60, 0.0}, 15 * kDeg} * p;
  const std::vector<GripFace> faces = PrismFaces(footprint, 0.14);
  const kinematics::RobotModel robot = Robot();
  GripPlannerConfig movement_only;
  movement_only.margin_weight_m_per_rad = 0.0;
  movement_only.squeeze_weight_m_per_n = 0.0;
  GripPlannerConfig margin_first;
  margin_first.margin_weight_m_per_rad = 100.0;
  for (const Pose2& from : {Pose2{}, kQ}) {
    const GripPlan near = PlanGrip(faces, footprint, from, robot, movement_only);
    const GripPlan safe = PlanGrip(faces, footprint, from, robot, margin_first);
    ASSERT_EQ(near.status, GripStatus::kOk) << near.message;
    ASSERT_EQ(safe.status, GripStatus::kOk) << safe.message;
    // Movement alone: no feasible pose moves less (beyond the tie tolerance).
    for (const GripCandidate& c : near.candidates) {
      if (c.feasible) {
        EXPECT_GE(c.movement_m, near.movement_m - 0.0011);
      }
    }
    // Margin first: no pair with a feasible pose holds by more.
    for (const GripCandidate& c : safe.candidates) {
      if (!c.feasible) continue;
      for (const PairQuality& q : safe.pairs) {
        if ((q.face_a == c.face_left && q.face_b == c.face_right) ||
            (q.face_b == c.face_left && q.face_a == c.face_right)) {
          EXPECT_LE(q.friction.margin_rad, safe.friction.margin_rad + 1e-12);
        }
      }
      // Each score: the movement and the pair's cost.
      EXPECT_GE(c.score_m, c.movement_m);
    }
    EXPECT_GE(safe.friction.margin_rad, near.friction.margin_rad);
  }
  // Each weight on its own term: a score is the movement, the margin's weight times the
  // margin the pair lacks, and the squeeze's weight times its squeeze.
  GripPlannerConfig weighted;
  weighted.margin_weight_m_per_rad = 0.3;
  weighted.squeeze_weight_m_per_n = 0.02;
  const GripPlan plan = PlanGrip(faces, footprint, Pose2{}, robot, weighted);
  ASSERT_EQ(plan.status, GripStatus::kOk) << plan.message;
  const double full = std::atan(weighted.friction / weighted.friction_safety);
  int checked = 0;
  for (const GripCandidate& c : plan.candidates) {
    for (const PairQuality& q : plan.pairs) {
      if ((q.face_a == c.face_left && q.face_b == c.face_right) ||
          (q.face_b == c.face_left && q.face_a == c.face_right)) {
        const double cost = weighted.margin_weight_m_per_rad * (full - q.friction.margin_rad) +
                            weighted.squeeze_weight_m_per_n * q.friction.squeeze_n;
        EXPECT_NEAR(c.score_m - c.movement_m, cost, 1e-9);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

TEST(PlanGripMotion, SqueezesAtLeastWhatThePairNeedsForTheBelievedWeight) {
  const kinematics::RobotModel robot = Robot();
  const sim::ObjectSpec box;
  const std::vector<GripFace> faces = Faces(box, {"left", "right"});
  GripPlannerConfig config;
  const GripPlan plan = PlanGrip(faces, sim::ObjectFootprint(box), kQ, robot, config);
  ASSERT_EQ(plan.status, GripStatus::kOk);
  GripMotionConfig light;
  light.squeeze_force_n = 2.0;
  light.contact_force_n = 0.5;
  // 0.5 kg believed, friction 1/3 after the safety factor: 7.36 N a hand, above the 2 N asked.
  const GripMotion raised = PlanGripMotion(plan, 0.15, robot, config, light);
  EXPECT_NEAR(raised.config.squeeze_force_n, 0.5 * 0.5 * 9.81 * 3.0, 1e-9);
  // The default 15 N is more than that: kept.
  EXPECT_EQ(PlanGripMotion(plan, 0.15, robot, config, {}).config.squeeze_force_n, 15.0);
}

}  // namespace
}  // namespace planegrip::planning
