// The planegrip program end to end: real processes, real files, exit codes and messages.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <chrono>
#include <thread>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "planegrip/io/png_io.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/trial_io.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/perception/segmentation_score.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/sim/scene.hpp"
#include "support/load_sag.hpp"
#include "support/synthetic_scene.hpp"
#include "support/temp_dir.hpp"
#include "support/test_data.hpp"

namespace planegrip {
namespace {

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Outcome RunPlanegrip(const std::string& arguments, const testing::TempDir& dir) {
  const std::string log = dir.File("log.txt");
  const std::string command =
      std::string(PLANEGRIP_BINARY) + " " + arguments + " > " + log + " 2>&1";
  const int status = std::system(command.c_str());
  Outcome outcome;
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  outcome.output = text.str();
  return outcome;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// A box on the floor seen by the pico flex, written as a 16-bit PNG in millimetres.
std::string WriteBoxFrame(const testing::TempDir& dir) {
  testing::Scene scene;
  scene.boxes.push_back({{0.5725, 0.0, 0.075}, {0.205, 0.270, 0.150}, 0.0});
  scene.X_WC = testing::LookingForward({0.20, 0.35, 0.45}, 35 * M_PI / 180, -35 * M_PI / 180);
  const sensor::PinholeCamera camera =
      sensor::CameraFromFov(224, 171, 60 * M_PI / 180, 45 * M_PI / 180);
  const sensor::DepthImage depth = testing::RenderDepth(scene, camera);
  io::WriteGray16Png(dir.File("box.png"), depth.width, depth.height, depth.data);
  return dir.File("box.png");
}

TEST(PlanegripDetect, WritesAllOutputsForAPngWithIntrinsics) {
  testing::TempDir dir;
  const std::string frame = WriteBoxFrame(dir);
  const sensor::PinholeCamera camera =
      sensor::CameraFromFov(224, 171, 60 * M_PI / 180, 45 * M_PI / 180);
  std::ostringstream intrinsics;
  intrinsics.precision(17);
  intrinsics << camera.fx_px << "," << camera.fy_px << "," << camera.cx_px << "," << camera.cy_px;
  const Outcome run = RunPlanegrip("detect " + frame + " --intrinsics " + intrinsics.str() +
                                       " --repeat 3 --out " + dir.File("out"),
                                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json planes = ReadJson(dir.File("out/planes.json"));
  EXPECT_EQ(planes["status"], "ok");
  EXPECT_GE(planes["planes"].size(), 4u);  // floor, front, left side, top
  EXPECT_EQ(planes["runs"], 3);
  EXPECT_GT(planes["runtime_ms"].get<double>(), 0.0);
  const auto& first = planes["planes"][0];
  for (const char* key :
       {"normal", "offset_m", "centroid_m", "pixels", "area_m2", "rms_m", "hull_m"}) {
    EXPECT_TRUE(first.contains(key)) << key;
  }
  const sensor::DepthImage labels = io::ReadDepthPng(dir.File("out/labels.png"));
  EXPECT_EQ(labels.width, 224);
  EXPECT_EQ(labels.height, 171);
  int max_label = 0;
  for (uint16_t l : labels.data) max_label = std::max<int>(max_label, l);
  EXPECT_EQ(max_label, static_cast<int>(planes["planes"].size()));
  EXPECT_TRUE(std::filesystem::file_size(dir.File("out/overlay.png")) > 100);
  EXPECT_TRUE(std::filesystem::file_size(dir.File("out/planes.ply")) > 100);
  EXPECT_NE(run.output.find("planes.json"), std::string::npos);
}

TEST(PlanegripDetect, ReadsTheRealKinectFrameWithItsCameraFile) {
  PLANEGRIP_REQUIRE_DATA("kinect-box/box_142255.814212_depth_mm.png");
  testing::TempDir dir;
  const Outcome run =
      RunPlanegrip("detect " + testing::DataFile("kinect-box/box_142255.814212_depth_mm.png") +
                       " --camera " + PLANEGRIP_SOURCE_DIR +
                       "/config/sensors/kinect_box.yaml --preset kinect --out " + dir.File("out"),
                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_GE(ReadJson(dir.File("out/planes.json"))["planes"].size(), 4u);
}

TEST(PlanegripDetect, BadInputExitsNonZeroWithAMessageNamingIt) {
  testing::TempDir dir;
  const std::string frame = WriteBoxFrame(dir);
  const std::string out = " --out " + dir.File("out");
  struct Case {
    std::string arguments, expected;
  };
  const std::vector<Case> cases = {
      {"detect " + dir.File("missing.png") + " --intrinsics 1,1,1,1" + out, "missing.png"},
      {"detect " + frame + out, "--camera"},
      {"detect " + frame + " --intrinsics 1,2,x,4" + out, "--intrinsics"},
      {"detect " + frame + " --intrinsics 1,2,3" + out, "four numbers"},
      {"detect " + dir.Write("notes.txt", "hi") + out, "unknown input type"},
      {"detect " + dir.Write("fake.pcd", "not a cloud") + out, "fake.pcd"},
      {"detect " + dir.Write("fake.range", "not a raster") + out, "fake.range"},
      {"detect " + frame + " --camera " + dir.Write("cam.yaml", "camera: {width_px: 1}") + out,
       "camera.height_px"},
      {"detect " + frame + " --intrinsics 200,200,112,85 --preset fancy" + out, "fancy"},
      {"detect " + frame + " --intrinsics 200,200,112,85 --repeat 0" + out, "repeat"},
      {"detect " + frame + " --intrinsics 200,200,112,85", "--out"},
      {"detect " + frame + " --intrinsics 200,200,1e9,85" + out, "principal point"},
      {"detect " + frame + " --intrinsics 200,200,112,-1" + out, "outside the 224 x 171 image"},
      {"detect " + frame + " --intrinsics 200,200,112,85 --depth-scale nan" + out,
       "--depth-scale: 'nan' is not a finite number in (0, 1]"},
      {"detect " + frame + " --intrinsics 200,200,112,85 --depth-scale inf" + out, "--depth-scale"},
      {"detect " + frame + " --intrinsics 200,200,112,85 --depth-scale 0" + out, "--depth-scale"},
      {"eval-segcomp " + dir.path().string() + " --tolerance nan", "--tolerance"},
      {"frobnicate", "frobnicate"},
  };
  for (const Case& c : cases) {
    const Outcome run = RunPlanegrip(c.arguments, dir);
    EXPECT_EQ(run.exit_code, 2) << c.arguments;
    EXPECT_NE(run.output.find(c.expected), std::string::npos)
        << c.arguments << "\n  printed: " << run.output;
  }
}

TEST(PlanegripEvalSegComp, PrintsTheHooverTableAndWritesJson) {
  PLANEGRIP_REQUIRE_DATA("segcomp-abw/abw.test.0.range");
  testing::TempDir dir;
  const Outcome run = RunPlanegrip(
      "eval-segcomp " + testing::DataFile("segcomp-abw") + " --json " + dir.File("abw.json"), dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* column :
       {"GT", "correct", "orient_deg", "over", "under", "missed", "noise", "mean", "abw.test.9"}) {
    EXPECT_NE(run.output.find(column), std::string::npos) << column;
  }
  const nlohmann::json json = ReadJson(dir.File("abw.json"));
  ASSERT_EQ(json["images"].size(), 10u);
  EXPECT_DOUBLE_EQ(json["tolerance"].get<double>(), 0.8);
  // Each image's counts are the library's (the preset's detector, Hoover's scorer at
  // T = 0.8), and the fraction is their sum's ratio.
  perception::PlaneDetector detector(perception::DetectorPreset("segcomp-abw"));
  perception::PlaneDetection detection;
  int truth = 0, correct = 0;
  for (const nlohmann::json& image : json["images"]) {
    const std::string base = testing::DataFile("segcomp-abw/" + image["image"].get<std::string>());
    SCOPED_TRACE(base);
    const sensor::OrganizedCloud cloud = io::ReadSegCompRange(base + ".range");
    detector.Detect(cloud, &detection);
    const perception::SegmentationScore s = perception::ScoreDetection(
        detection, cloud, io::ReadSunRaster(base + ".gt-seg").pixels, 0.8);
    EXPECT_EQ(image["truth_regions"].get<int>(), s.truth_regions);
    EXPECT_EQ(image["correct"].get<int>(), s.correct);
    EXPECT_EQ(image["over"].get<int>(), s.over);
    EXPECT_EQ(image["under"].get<int>(), s.under);
    EXPECT_EQ(image["noise"].get<int>(), s.noise);
    truth += s.truth_regions, correct += s.correct;
  }
  EXPECT_EQ(truth, 192);  // the ten images' ground truth (docs/BENCHMARK.md)
  EXPECT_DOUBLE_EQ(json["correct_fraction"].get<double>(), static_cast<double>(correct) / truth);
}

TEST(PlanegripEvalSegComp, ADirectoryWithoutImagesIsAnError) {
  testing::TempDir dir;
  const Outcome run = RunPlanegrip("eval-segcomp " + dir.path().string(), dir);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("no abw.test.N.range"), std::string::npos) << run.output;
  // An image number too large for any SegComp set is named, not an internal error.
  dir.Write("abw.test.99999999999999999999.range", "");
  dir.Write("abw.test.99999999999999999999.gt-seg", "");
  const Outcome huge = RunPlanegrip("eval-segcomp " + dir.path().string(), dir);
  EXPECT_EQ(huge.exit_code, 2);
  EXPECT_NE(huge.output.find("abw.test.99999999999999999999.range: image number 999999999999..."),
            std::string::npos)
      << huge.output;
}

TEST(PlanegripPlanViews, ReproducesThePapersObservationPositions) {
  testing::TempDir dir;
  const Outcome run =
      RunPlanegrip("plan-views --scene " + std::string(PLANEGRIP_SOURCE_DIR) +
                       "/config/scenes/paper_box.yaml --json " + dir.File("views.json"),
                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("P = (154.7, -450.3) mm at 45.0 deg"), std::string::npos) << run.output;
  const nlohmann::json json = ReadJson(dir.File("views.json"));
  EXPECT_EQ(json["status"], "ok");
  EXPECT_TRUE(json["D_t_m"].is_null());
  EXPECT_NEAR(json["D_b_m"].get<double>(), 0.2759, 1e-4);
  EXPECT_NEAR(json["D_h_m"].get<double>(), 0.1268, 1e-4);
  EXPECT_NEAR(json["Q"]["y_m"].get<double>(), 0.4503, 1e-4);
  EXPECT_NEAR(json["Q"]["yaw_deg"].get<double>(), -45.0, 0.1);
  EXPECT_TRUE(json["checks"]["P"]["ok"].get<bool>());
}

TEST(PlanegripPlanViews, TakesTheFieldOfViewFromASensorFile) {
  testing::TempDir dir;
  const Outcome run =
      RunPlanegrip("plan-views --scene " + std::string(PLANEGRIP_SOURCE_DIR) +
                       "/config/scenes/paper_box.yaml --camera " + PLANEGRIP_SOURCE_DIR +
                       "/config/sensors/pico_flex.yaml --json " + dir.File("v.json"),
                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // 60 deg instead of the paper's 62: D_h = 270 sin(165) / sin(30) mm; D is still D_b.
  const nlohmann::json json = ReadJson(dir.File("v.json"));
  EXPECT_NEAR(json["D_h_m"].get<double>(), 0.270 * std::sin(165 * M_PI / 180) / 0.5, 1e-4);
  EXPECT_NEAR(json["P"]["y_m"].get<double>(), -0.4503, 1e-4);
}

TEST(PlanegripPlanViews, ABadSceneIsAnErrorNamingTheKey) {
  testing::TempDir dir;
  const Outcome missing = RunPlanegrip("plan-views --scene " + dir.File("none.yaml"), dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.yaml"), std::string::npos);
  const Outcome bad = RunPlanegrip(
      "plan-views --scene " + dir.Write("bad.yaml", "object: {shape: box, size_m: [1, 0, 1]}"),
      dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("object.size_m"), std::string::npos) << bad.output;
}

TEST(PlanegripPlanGrip, ReproducesSection61FromTheScenesFaces) {
  testing::TempDir dir;
  const Outcome run = RunPlanegrip("plan-grip --scene " + std::string(PLANEGRIP_SOURCE_DIR) +
                                       "/config/scenes/paper_box.yaml --faces front,left,right "
                                       "--from 0.1547,0.4503,-45 --json " +
                                       dir.File("grip.json"),
                                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = ReadJson(dir.File("grip.json"));
  EXPECT_EQ(json["status"], "ok");
  EXPECT_EQ(json["pair"][0], "left");
  EXPECT_EQ(json["pair"][1], "right");
  EXPECT_NEAR(json["pose"]["y_m"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(json["pose"]["yaw_deg"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(json["movement_m"].get<double>(), 0.457, 0.010);
  EXPECT_EQ(json["joints_deg"]["left"].size(), 4u);
  EXPECT_GT(json["candidates"].size(), 10u);
  bool any_reason = false;
  for (const auto& c : json["candidates"]) {
    any_reason = any_reason || !c["rejected_because"].get<std::string>().empty();
  }
  EXPECT_TRUE(any_reason);
}

TEST(PlanegripPlanGrip, PlansFromDetectedPlanesInTheCameraFrame) {
  // The paper box's left and right faces as planes.json records, seen from Q: written in the
  // camera frame through the URDF's X_BC, the way `planegrip detect` writes them.
  testing::TempDir dir;
  const kinematics::RobotModel robot = io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                                                          "/config/robot/planegrip_quadruped.urdf");
  const Pose2 q{{0.1547, 0.4503}, -45 * M_PI / 180};
  const Eigen::Isometry3d X_CW = kinematics::CameraPoseInWorld(robot, q).inverse();
  nlohmann::json planes = nlohmann::json::array();
  for (const sim::SceneFace& face : sim::ObjectFaces(sim::ObjectSpec{}, Pose2{})) {
    if (face.name != "left" && face.name != "right") continue;
    const Eigen::Vector3d n = X_CW.linear() * face.normal_W, c = X_CW * face.centre_W;
    nlohmann::json hull = nlohmann::json::array();
    for (const auto& p : face.outline_W) {
      const Eigen::Vector3d h = X_CW * p;
      hull.push_back({h.x(), h.y(), h.z()});
    }
    planes.push_back({{"normal", {n.x(), n.y(), n.z()}},
                      {"offset_m", -n.dot(c)},
                      {"centroid_m", {c.x(), c.y(), c.z()}},
                      {"area_m2", face.area_m2},
                      {"hull_m", hull}});
  }
  std::ofstream(dir.File("planes.json")) << nlohmann::json{{"planes", planes}}.dump();
  const Outcome run = RunPlanegrip("plan-grip --planes " + dir.File("planes.json") +
                                       " --pose 0.1547,0.4503,-45 --json " + dir.File("grip.json"),
                                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json json = ReadJson(dir.File("grip.json"));
  // The planner takes the pose nearest Q on the box's axis: the one farthest back from the box
  // that each hand still reaches at its face centre, 40 mm out from it (the approach) and
  // 60 mm above it (the lift), the hand level and across the box. The elbow is straight
  // there: the wrist, L3 behind the tip, lies L1 + L2 from the hip. Whichever target is
  // farthest sets the stance.
  const planning::GripPlannerConfig plan_config;
  const sim::ObjectSpec box;
  double ahead = std::numeric_limits<double>::infinity();  // box centre ahead of the base
  for (int leg : {robot.left_hand, robot.right_hand}) {
    const kinematics::LegModel& arm = robot.legs[leg];
    const double side = arm.p_BH.y() > 0 ? 1.0 : -1.0;  // the hand points across, inwards
    const double face_y = side * 0.5 * box.size_m.y(), face_z = 0.5 * box.size_m.z();
    for (const auto& [y, z] :
         {std::make_pair(face_y, face_z),
          std::make_pair(face_y + side * plan_config.approach_clearance_m, face_z),
          std::make_pair(face_y, face_z + plan_config.lift_m)}) {
      const double dy = y + side * arm.hand_m - arm.p_BH.y(), dz = z - arm.p_BH.z();
      const double reach = arm.upper_arm_m + arm.forearm_m;
      ahead = std::min(ahead, arm.p_BH.x() + std::sqrt(reach * reach - dy * dy - dz * dz));
    }
  }
  const double straight_elbow_x = box.X_WO.position_m.x() - ahead;
  EXPECT_NEAR(json["pose"]["x_m"].get<double>(), straight_elbow_x, 1e-4);
  EXPECT_NEAR(json["pose"]["y_m"].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(json["movement_m"].get<double>(), 0.457, 0.010);
}

// However many planes come in, the output stays short, and too many are refused by name.
TEST(PlanegripPlanGrip, BoundsItsInputAndItsOutput) {
  testing::TempDir dir;
  // n vertical planes facing the sensor, all parallel: n (n - 1) / 2 pairs, none grippable.
  const auto planes = [&](int n) {
    nlohmann::json list = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      const double z = 0.3 + 0.01 * i;
      list.push_back({{"normal", {0, 0, -1}},
                      {"offset_m", z},
                      {"centroid_m", {0, 0, z}},
                      {"area_m2", 0.01},
                      {"hull_m", {{-0.05, -0.05, z}, {0.05, -0.05, z}, {0.05, 0.05, z}}}});
    }
    return dir.Write("p" + std::to_string(n) + ".json", nlohmann::json{{"planes", list}}.dump());
  };
  const Outcome many = RunPlanegrip("plan-grip --planes " + planes(65) + " --pose 0,0,0", dir);
  EXPECT_EQ(many.exit_code, 2);
  EXPECT_NE(many.output.find("p65.json: 65 planes; plan-grip takes at most 64"), std::string::npos)
      << many.output;
  const Outcome most = RunPlanegrip("plan-grip --planes " + planes(64) + " --pose 0,0,0", dir);
  EXPECT_EQ(most.exit_code, 1) << most.output;
  EXPECT_LE(std::count(most.output.begin(), most.output.end(), '\n'), 13) << most.output;
  EXPECT_NE(most.output.find("more left out (all in --json)"), std::string::npos) << most.output;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const Outcome twice =
      RunPlanegrip("plan-grip --scene " + scene + " --faces left,right,left --from 0,0,0", dir);
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.output.find("--faces: 'left' is listed twice"), std::string::npos)
      << twice.output;
  const Outcome overlap =
      RunPlanegrip("plan-grip --scene " + scene + " --faces all,left --from 0,0,0", dir);
  EXPECT_EQ(overlap.exit_code, 0) << overlap.output;
  EXPECT_NE(overlap.output.find("5 faces"), std::string::npos) << overlap.output;
}

TEST(PlanegripPlanGrip, FailuresAreStatusesAndBadInputIsAnError) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const Outcome no_pair =
      RunPlanegrip("plan-grip --scene " + scene + " --faces front,left --from 0,0,0 --json " +
                       dir.File("g.json"),
                   dir);
  EXPECT_EQ(no_pair.exit_code, 1);  // a plan, with a status saying why not
  EXPECT_EQ(ReadJson(dir.File("g.json"))["status"], "no_parallel_pair");
  const Outcome unknown =
      RunPlanegrip("plan-grip --scene " + scene + " --faces front,bottom --from 0,0,0", dir);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("no face 'bottom'"), std::string::npos) << unknown.output;
  const Outcome pose = RunPlanegrip("plan-grip --scene " + scene + " --faces all --from 0,0", dir);
  EXPECT_EQ(pose.exit_code, 2);
  EXPECT_NE(pose.output.find("--from"), std::string::npos);
  const Outcome planes = RunPlanegrip(
      "plan-grip --planes " + dir.Write("p.json", "{\"planes\": [{\"normal\": [1, 0]}]}") +
          " --pose 0,0,0",
      dir);
  EXPECT_EQ(planes.exit_code, 2);
  EXPECT_NE(planes.output.find("planes[0]"), std::string::npos) << planes.output;
  const Outcome robot =
      RunPlanegrip("plan-grip --scene " + scene + " --faces all --from 0,0,0 --robot " +
                       dir.Write("r.urdf", "<robot name='x'/>"),
                   dir);
  EXPECT_EQ(robot.exit_code, 2);
  EXPECT_NE(robot.output.find("r.urdf"), std::string::npos);
}

// A robot the simulator cannot model (hands with collision boxes of a nanometre: MuJoCo
// refuses bodies that light) is found before the mission or the series begins, with the scene
// and the robot named; nothing is written.
TEST(PlanegripMission, APhysicsModelMuJoCoRefusesIsFoundBeforeAnythingRuns) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  std::string urdf =
      ReadText(std::string(PLANEGRIP_SOURCE_DIR) + "/config/robot/planegrip_quadruped.urdf");
  const std::string hand = "<geometry><box size=\"0.10 0.050 0.040\"/></geometry></collision>";
  for (size_t at = urdf.find(hand); at != std::string::npos; at = urdf.find(hand, at)) {
    urdf.replace(at, hand.size(),
                 "<geometry><box size=\"1e-9 1e-9 1e-9\"/></geometry></collision>");
  }
  const std::string robot = dir.Write("tiny_hands.urdf", urdf);
  for (const std::string& command :
       {"mission --scene " + scene + " --robot " + robot + " --out " + dir.File("m"),
        "trials --scene " + scene + " --robot " + robot + " --runs 3 --out " + dir.File("t")}) {
    const Outcome run = RunPlanegrip(command, dir);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find("paper_box.yaml with " + robot +
                              ": the simulator cannot model this object and robot"),
              std::string::npos)
        << run.output;
    EXPECT_EQ(run.output.find("observe O"), std::string::npos) << run.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("m/report.json")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("t/runs.csv")));
}

TEST(PlanegripMission, RunsThePaperSceneAndWritesItsReport) {
  testing::TempDir dir;
  const Outcome run =
      RunPlanegrip("mission --scene " + std::string(PLANEGRIP_SOURCE_DIR) +
                       "/config/scenes/paper_box.yaml --seed 3 --out " + dir.File("m"),
                   dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* phase : {"observe O", "plan views", "observe P", "observe Q", "fuse views",
                            "plan grip", "plan arm motion", "grip, lift, carry", "physics:"}) {
    EXPECT_NE(run.output.find(phase), std::string::npos) << phase;
  }
  const nlohmann::json report = ReadJson(dir.File("m/report.json"));
  EXPECT_EQ(report["terminal_state"], "carried");
  EXPECT_TRUE(report["success"].get<bool>());
  EXPECT_TRUE(report["physics"]["carried"].get<bool>());
  // The box rises with the hands by the lift, less what its weight bends the servos at the
  // contact posture the report gives (tests/support/load_sag.hpp; 1 mm for what that leaves
  // out, as in GripPhysics.AHeldBoxStaysHeldOverTheCarry).
  planning::GripMotion motion;
  motion.contact.left = report["motion"]["contact"]["left_rad"].get<std::array<double, 4>>();
  motion.contact.right = report["motion"]["contact"]["right_rad"].get<std::array<double, 4>>();
  motion.config.servo_stiffness_nm_per_rad =
      report["motion"]["servo_stiffness_nm_per_rad"].get<double>();
  const double sag = testing::LoadSag(
      io::LoadRobotModel(std::string(PLANEGRIP_SOURCE_DIR) +
                         "/config/robot/planegrip_quadruped.urdf"),
      motion,
      io::LoadScene(std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml")
          .object.mass_kg);
  EXPECT_NEAR(report["physics"]["clearance_after_lift_m"].get<double>(),
              report["motion"]["lift_m"].get<double>() - sag, 0.001);
  EXPECT_NEAR(report["physics"]["carried_m"].get<double>(), 1.0, 1e-3);
  EXPECT_FALSE(report["arms_stowed"].get<bool>());  // holding the box
  EXPECT_EQ(report["motion"]["status"], "ok");
  ASSERT_EQ(report["views"].size(), 4u);  // O, P, Q and the pre-grip view G1
  EXPECT_EQ(report["views"][3]["name"], "G1");
  EXPECT_TRUE(report["views"][3]["correction"]["applied"].get<bool>());
  EXPECT_EQ(report["views"][3]["correction"]["fixed_directions"], 2);
  EXPECT_EQ(report["views"][3]["correction"]["std_mm"].size(), 2u);
  EXPECT_GT(report["pregrip"]["back_off_m"].get<double>(), 0.1);
  EXPECT_NEAR(report["object_estimate"]["width_m"].get<double>(), 0.270, 0.020);
  EXPECT_NEAR(report["object_estimate"]["grip_faces_apart_m"].get<double>(), 0.270, 0.030);
  EXPECT_DOUBLE_EQ(report["object_truth"]["width_m"].get<double>(), 0.270);
  EXPECT_EQ(report["grip"]["status"], "ok");
  for (const char* file :
       {"m/view_O_depth.png", "m/view_P_overlay.png", "m/views.png", "m/grip.svg",
        "m/fused_planes.ply", "m/physics.csv", "m/run.png", "m/run.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.File(file))) << file;
  }
  const sensor::DepthImage depth = io::ReadDepthPng(dir.File("m/view_O_depth.png"));
  EXPECT_EQ(depth.width, 224);
}

TEST(PlanegripMission, TakesTheRunSettingsFromTheScene) {
  testing::TempDir dir;
  const std::string config = std::string(PLANEGRIP_SOURCE_DIR) + "/config";
  const std::string scene =
      dir.Write("s.yaml", "object: {shape: box}\nrobot: {description: " + config +
                              "/robot/planegrip_quadruped.urdf}\nsensor: " + config +
                              "/sensors/pico_flex.yaml\nmission: {order: OQP, carry_m: 0.5}\n"
                              "noise: {enabled: false}\n");
  const Outcome run = RunPlanegrip("mission --scene " + scene + " --out " + dir.File("m"), dir);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json report = ReadJson(dir.File("m/report.json"));
  EXPECT_EQ(report["views"][1]["name"], "Q");  // O-Q-P
  EXPECT_NEAR(report["physics"]["carried_m"].get<double>(), 0.5, 1e-3);
  // A bad setting stops the program before it runs, naming the key.
  const std::string bad = dir.Write("b.yaml", "object: {shape: box}\nmission: {order: QPO}\n");
  const Outcome refused = RunPlanegrip("mission --scene " + bad + " --out " + dir.File("x"), dir);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("mission.order"), std::string::npos) << refused.output;
}

TEST(PlanegripTrials, ShardsMergeIntoTheSameRunsAsOneSeries) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string common = "trials --scene " + scene + " --runs 6 --seed 11 --out ";
  ASSERT_EQ(RunPlanegrip(common + dir.File("all"), dir).exit_code, 0);
  ASSERT_EQ(RunPlanegrip(common + dir.File("a") + " --shard 0/2", dir).exit_code, 0);
  ASSERT_EQ(RunPlanegrip(common + dir.File("b") + " --shard 1/2", dir).exit_code, 0);
  const Outcome merged = RunPlanegrip(
      "trials merge " + dir.File("a") + " " + dir.File("b") + " --out " + dir.File("m"), dir);
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  const auto all = io::ReadRunsCsv(dir.File("all/runs.csv"));
  const auto joined = io::ReadRunsCsv(dir.File("m/runs.csv"));
  ASSERT_EQ(all.size(), 6u);
  ASSERT_EQ(joined.size(), 6u);
  for (size_t i = 0; i < all.size(); ++i) {  // all but the wall-clock computation time
    EXPECT_EQ(joined[i].seed, all[i].seed);
    EXPECT_EQ(joined[i].terminal_state, all[i].terminal_state);
    EXPECT_DOUBLE_EQ(joined[i].width_error_mm, all[i].width_error_mm);
    EXPECT_DOUBLE_EQ(joined[i].grip_position_error_mm, all[i].grip_position_error_mm);
  }
  const nlohmann::json summary = ReadJson(dir.File("m/summary.json"));
  EXPECT_EQ(summary["runs"], 6);
  EXPECT_EQ(summary["reached_grip_pose"], 6);
  EXPECT_EQ(summary["successes"], 6);
  EXPECT_DOUBLE_EQ(summary["success_rate"].get<double>(), 1.0);
  EXPECT_EQ(summary["terminal_states"]["carried"], 6);
  EXPECT_GT(summary["plane_centre_error_mm"]["front"]["O"]["count"].get<int>(), 0);
  for (const char* file : {"m/fig13_plane_centres.png", "m/fig14_positions.svg"}) {
    EXPECT_TRUE(std::filesystem::exists(dir.File(file))) << file;
  }
  // Shard specs are parsed strictly, before anything runs.
  for (const char* spec : {"2/2", "0/4/2", "0/4x", "-1/2", " 0/2", "0/0", "1/1000001"}) {
    const Outcome bad = RunPlanegrip(common + dir.File("c") + " --shard '" + spec + "'", dir);
    EXPECT_EQ(bad.exit_code, 2) << spec;
    EXPECT_NE(bad.output.find("--shard: expected i/n"), std::string::npos) << bad.output;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("c/runs.csv")));
}

// trials merge takes only the shards of one series, whole, with valid rows: anything else is a
// named error (exit 2) and no merged output.
TEST(PlanegripTrials, MergeRefusesShardsThatAreNotOneWholeSeries) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string common = "trials --scene " + scene + " --runs 4 --seed 11 --out ";
  ASSERT_EQ(RunPlanegrip(common + dir.File("a") + " --shard 0/2", dir).exit_code, 0);
  ASSERT_EQ(RunPlanegrip(common + dir.File("b") + " --shard 1/2", dir).exit_code, 0);
  namespace fs = std::filesystem;
  // A copy of shard b with one file changed by `edit` (its text in, the new text out).
  int copies = 0;
  const auto changed = [&](const std::string& file,
                           const std::function<std::string(std::string)>& edit) {
    const std::string copy = dir.File("b" + std::to_string(++copies));
    fs::copy(dir.File("b"), copy, fs::copy_options::recursive);
    const std::string text = ReadText(copy + "/" + file);
    std::ofstream(copy + "/" + file, std::ios::trunc) << edit(text);
    return copy;
  };
  const auto replace = [](const std::string& from, const std::string& to) {
    return [from, to](std::string text) {
      const size_t at = text.find(from);
      return at == std::string::npos ? text : text.replace(at, from.size(), to);
    };
  };
  const auto last_row = [](std::string text) {  // drop the last run
    text.pop_back();
    return text.substr(0, text.rfind('\n') + 1);
  };
  const auto row_field = [](int field, const std::string& value) {
    return [field, value](std::string text) {  // in the first data row
      size_t at = text.find('\n') + 1;
      for (int k = 0; k < field; ++k) at = text.find(',', at) + 1;
      const size_t end = text.find_first_of(",\n", at);
      return text.replace(at, end - at, value);
    };
  };
  const struct {
    std::string second, expected;
  } cases[] = {
      {dir.File("a"), "is also"},  // the same shard twice
      {changed("series.json", replace("\"seed\": 11", "\"seed\": 12")), "seed '12' differs"},
      {changed("series.json", replace("\"runs\": 4", "\"runs\": 6")), "runs '6' differs"},
      {changed("series.json", replace("\"scene_fnv1a\": \"", "\"scene_fnv1a\": \"0")),
       "scene contents"},
      {changed("series.json", replace("1/2", "1/3")), "number of shards '3' differs"},
      {changed("series.json", replace("\"slip_scale\": 1.0", "\"slip_scale\": 2.0")),
       "slip_scale '2.000000' differs"},
      {changed("series.json", replace("\"pose_correction\": true", "\"pose_correction\": false")),
       "pose_correction 'false' differs"},
      // A false carry is a carried state the judge denied, never a success too.
      {changed("runs.csv", row_field(4, "1")), "false_carry '1' disagrees"},
      {changed("runs.csv", last_row), "holds 1 of its 2 runs"},
      {changed("runs.csv", row_field(0, "-1")), "run '-1' is not a run number"},
      {changed("runs.csv", row_field(0, "0")), "run 0 is not one of shard 1/2's runs"},
      {changed("runs.csv", row_field(1, "5")), "has seed 5"},
      {changed("runs.csv", row_field(2, "teleported")), "'teleported' is not a mission state"},
      {changed("runs.csv", row_field(3, "yes")), "success 'yes' must be 0 or 1"},
      {changed("runs.csv", row_field(3, "0")), "a carried run is a success or a false carry"},
      {changed("runs.csv", row_field(6, "12abc")), "'12abc' is not a number"},
      {changed("series.json", [](std::string) { return std::string("{"); }), "not a series.json"},
  };
  for (const auto& c : cases) {
    const Outcome run = RunPlanegrip(
        "trials merge " + dir.File("a") + " " + c.second + " --out " + dir.File("m"), dir);
    EXPECT_EQ(run.exit_code, 2) << c.expected << "\n" << run.output;
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << c.expected << "\n" << run.output;
  }
  const Outcome missing =
      RunPlanegrip("trials merge " + dir.File("a") + " --out " + dir.File("m"), dir);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("shard 1/2 is missing"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir.File("m/runs.csv")));
  // And the two true shards merge.
  EXPECT_EQ(
      RunPlanegrip(
          "trials merge " + dir.File("a") + " " + dir.File("b") + " --out " + dir.File("m"), dir)
          .exit_code,
      0);
  EXPECT_EQ(io::ReadRunsCsv(dir.File("m/runs.csv")).size(), 4u);
}

TEST(PlanegripConfigDump, PrintsAPresetThatLoadsBack) {
  testing::TempDir dir;
  // Every field of every preset comes back as it went out (segcomp-abw's differ from the
  // defaults in most fields, so a field the dump leaves out shows as the default).
  for (const std::string& name : perception::DetectorPresetNames()) {
    SCOPED_TRACE(name);
    const Outcome run = RunPlanegrip("config dump --preset " + name, dir);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const perception::PlaneDetectorConfig dut =
        io::LoadDetectorConfig(dir.Write(name + ".yaml", run.output));
    const perception::PlaneDetectorConfig want = perception::DetectorPreset(name);
    EXPECT_EQ(dut.cell_size_px, want.cell_size_px);
    EXPECT_DOUBLE_EQ(dut.normal_tolerance_rad, want.normal_tolerance_rad);
    EXPECT_EQ(dut.max_noise_cells, want.max_noise_cells);
    EXPECT_DOUBLE_EQ(dut.min_valid_fraction, want.min_valid_fraction);
    EXPECT_DOUBLE_EQ(dut.planarity_sigmas, want.planarity_sigmas);
    EXPECT_DOUBLE_EQ(dut.depth_jump_ratio, want.depth_jump_ratio);
    EXPECT_DOUBLE_EQ(dut.merge_distance_sigmas, want.merge_distance_sigmas);
    EXPECT_DOUBLE_EQ(dut.pixel_distance_sigmas, want.pixel_distance_sigmas);
    EXPECT_EQ(dut.refine_boundaries, want.refine_boundaries);
    EXPECT_EQ(dut.grow_pixels, want.grow_pixels);
    EXPECT_EQ(dut.leftover_min_pixels, want.leftover_min_pixels);
    EXPECT_EQ(dut.fit_interior_pixels, want.fit_interior_pixels);
    EXPECT_EQ(dut.split_creases, want.split_creases);
    EXPECT_DOUBLE_EQ(dut.split_rms_sigmas, want.split_rms_sigmas);
    EXPECT_DOUBLE_EQ(dut.split_gain, want.split_gain);
    EXPECT_DOUBLE_EQ(dut.noise.constant_m, want.noise.constant_m);
    EXPECT_DOUBLE_EQ(dut.noise.linear, want.noise.linear);
    EXPECT_DOUBLE_EQ(dut.noise.quadratic_per_m, want.noise.quadratic_per_m);
  }
  // The preset differs from the defaults where its comment says, so the check above can fail.
  const perception::PlaneDetectorConfig abw = perception::DetectorPreset("segcomp-abw");
  EXPECT_NE(abw.cell_size_px, perception::PlaneDetectorConfig{}.cell_size_px);
  EXPECT_NE(abw.normal_tolerance_rad, perception::PlaneDetectorConfig{}.normal_tolerance_rad);
}

// The link's commands meet bad input like every other: a message naming the device, option
// or fault, and exit 2, before anything runs.
TEST(PlanegripLink, BadDevicesRatesAndFaultsAreNamedErrors) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const struct {
    std::string arguments, expected;
  } cases[] = {
      {"mission --link " + dir.File("none") + " --out " + dir.File("o"),
       "cannot open the serial device"},
      {"mission --link /dev/null --out " + dir.File("o"), "/dev/null: not a serial device"},
      {"mission --link /dev/null --baud 1234 --out " + dir.File("o"), "--baud: 1234"},
      {"mission --scene " + scene + " --link /dev/null --out " + dir.File("o"), "excludes"},
      {"trials --scene " + scene + " --runs 1 --over-link --link-faults drop=2 --out " +
           dir.File("o"),
       "drop=) must be in [0, 1]"},
      {"trials --scene " + scene + " --runs 1 --over-link --link-faults bogus=1 --out " +
           dir.File("o"),
       "unknown fault 'bogus'"},
      {"trials --scene " + scene + " --runs 1 --over-link --link-faults drop --out " +
           dir.File("o"),
       "'drop' is not key=number"},
      {"trials --scene " + scene + " --runs 1 --link-faults drop=0.1 --out " + dir.File("o"),
       "requires --over-link"},
      {"emulator --scene " + scene + " --pty " + dir.Write("file", "x"), "not a symbolic link"},
      {"emulator --scene " + scene + " --pty " + dir.File("p") + " --drop-rate 1.5", "drop-rate"},
  };
  for (const auto& c : cases) {
    const Outcome out = RunPlanegrip(c.arguments, dir);
    EXPECT_EQ(out.exit_code, 2) << c.arguments << "\n" << out.output;
    EXPECT_NE(out.output.find(c.expected), std::string::npos) << c.arguments << "\n" << out.output;
  }
}

// runs.csv without its compute_ms column (the one field that is a time, not a result).
std::string ResultsOf(const std::string& runs_csv) {
  std::ifstream in(runs_csv);
  std::string line, all;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream split(line);
    for (std::string f; std::getline(split, f, ',');) fields.push_back(f);
    for (size_t i = 0; i < fields.size(); ++i) {
      if (i != 13) all += fields[i] + ",";
    }
    all += "\n";
  }
  return all;
}

int Rows(const std::string& runs_csv) {
  std::ifstream in(runs_csv);
  int lines = 0;
  for (std::string line; std::getline(in, line);) lines += !line.empty();
  return lines - 1;
}

TEST(PlanegripTrials, AnInterruptKeepsTheRunsDoneAndResumeCompletesTheSameSeries) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  // Two jobs whatever the machine's cores: a signal once two runs are in runs.csv leaves at
  // most two under way, so the series is cut short on any machine (with a job per core, 8
  // cores would have all 8 runs under way and nothing left to cut).
  const std::string series = "trials --scene " + scene + " --runs 8 --seed 4 --jobs 2 --out ";
  ASSERT_EQ(RunPlanegrip(series + dir.File("whole"), dir).exit_code, 0);
  // The same series, interrupted (SIGINT) once two runs are in runs.csv. The shell has
  // written the pid when system() returns.
  const std::string command = std::string(PLANEGRIP_BINARY) + " " + series + dir.File("cut") +
                              " > " + dir.File("cut.log") + " 2>&1 & echo $! > " + dir.File("pid");
  ASSERT_EQ(std::system(command.c_str()), 0);
  const int pid = std::stoi(ReadText(dir.File("pid")));
  // A bound on waiting, not a timing goal: generous enough for a sanitizer build.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(900);
  while (Rows(dir.File("cut/runs.csv")) < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid, SIGINT);
  while (kill(pid, 0) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const nlohmann::json cut = ReadJson(dir.File("cut/summary.json"));
  EXPECT_TRUE(cut["interrupted"].get<bool>());
  const int done = cut["runs"].get<int>();
  EXPECT_GE(done, 2);
  EXPECT_LT(done, 8) << ReadText(dir.File("cut.log"));
  EXPECT_EQ(Rows(dir.File("cut/runs.csv")), done);
  EXPECT_NE(ReadText(dir.File("cut.log")).find("--resume"), std::string::npos);
  // Resumed: the rest of the runs, and the same results as the series run whole.
  const Outcome resumed = RunPlanegrip("trials --resume " + dir.File("cut"), dir);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_FALSE(ReadJson(dir.File("cut/summary.json"))["interrupted"].get<bool>());
  EXPECT_EQ(ResultsOf(dir.File("cut/runs.csv")), ResultsOf(dir.File("whole/runs.csv")));
  EXPECT_EQ(Rows(dir.File("cut/runs.csv")), 8);
}

// --jobs runs missions in parallel and writes the same runs.csv as --jobs 1, row for row (but
// the wall-clock computation time); --slip-scale scales the slip and is recorded.
TEST(PlanegripTrials, ParallelJobsGiveTheSameRunsAndTheSlipScaleIsRecorded) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string series = "trials --scene " + scene + " --runs 6 --seed 9 --slip-scale 3 --out ";
  const Outcome one = RunPlanegrip(series + dir.File("one") + " --jobs 1", dir);
  ASSERT_TRUE(one.exit_code == 0 || one.exit_code == 1) << one.output;  // 3x slip may drop one
  const Outcome three = RunPlanegrip(series + dir.File("three") + " --jobs 3", dir);
  ASSERT_EQ(three.exit_code, one.exit_code) << three.output;
  EXPECT_NE(three.output.find("6/6"), std::string::npos) << three.output;  // every run counted
  EXPECT_EQ(ResultsOf(dir.File("three/runs.csv")), ResultsOf(dir.File("one/runs.csv")));
  const auto rows = io::ReadRunsCsv(dir.File("three/runs.csv"));
  ASSERT_EQ(rows.size(), 6u);
  for (size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i].run, static_cast<int>(i));  // in order
  EXPECT_DOUBLE_EQ(ReadJson(dir.File("three/summary.json"))["slip_scale"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(ReadJson(dir.File("three/series.json"))["slip_scale"].get<double>(), 3.0);
  // Three times the slip is another series than the default: its runs differ.
  const Outcome plain =
      RunPlanegrip("trials --scene " + scene + " --runs 6 --seed 9 --out " + dir.File("x1"), dir);
  ASSERT_NE(plain.exit_code, 2) << plain.output;
  EXPECT_NE(ResultsOf(dir.File("x1/runs.csv")), ResultsOf(dir.File("one/runs.csv")));
  EXPECT_DOUBLE_EQ(ReadJson(dir.File("x1/summary.json"))["slip_scale"].get<double>(), 1.0);
  const Outcome bad = RunPlanegrip(
      "trials --scene " + scene + " --runs 1 --slip-scale nan --out " + dir.File("bad"), dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--slip-scale"), std::string::npos) << bad.output;
}

TEST(PlanegripTrials, AnUnwritableOutputStopsBeforeTheFirstRun) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  dir.Write("file", "not a directory");
  const Outcome out =
      RunPlanegrip("trials --scene " + scene + " --runs 50 --out " + dir.File("file/sub"), dir);
  EXPECT_EQ(out.exit_code, 2) << out.output;
  EXPECT_NE(out.output.find(dir.File("file")), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("1/50"), std::string::npos) << "a run began: " << out.output;
}

// A series' directory is its own while it runs: a second trials (or a --resume) on the same
// --out is refused by name and touches nothing of it.
TEST(PlanegripTrials, ASecondTrialsOnTheSameOutputIsRefused) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string series = "trials --scene " + scene + " --runs 4 --seed 5 --jobs 1 --out ";
  const std::string command = std::string(PLANEGRIP_BINARY) + " " + series + dir.File("s") + " > " +
                              dir.File("first.log") + " 2>&1 & echo $! > " + dir.File("pid");
  ASSERT_EQ(std::system(command.c_str()), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(900);
  while (Rows(dir.File("s/runs.csv")) < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const Outcome second = RunPlanegrip(series + dir.File("s"), dir);
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_NE(second.output.find("another planegrip trials"), std::string::npos) << second.output;
  const Outcome resume = RunPlanegrip("trials --resume " + dir.File("s"), dir);
  EXPECT_EQ(resume.exit_code, 2) << resume.output;
  const int pid = std::stoi(ReadText(dir.File("pid")));
  while (kill(pid, 0) == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(Rows(dir.File("s/runs.csv")), 4) << ReadText(dir.File("first.log"));
  EXPECT_FALSE(ReadJson(dir.File("s/summary.json"))["interrupted"].get<bool>());
  // Once it has ended, the directory is free again.
  EXPECT_EQ(RunPlanegrip("trials --resume " + dir.File("s"), dir).exit_code, 0);
}

// A last row cut short (no newline: a write the disk ended part-way) is dropped on resume,
// said so, and its run runs again: the series ends as the whole one.
TEST(PlanegripTrials, ATornLastRowIsDroppedOnResumeAndItsRunRunsAgain) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string series = "trials --scene " + scene + " --runs 3 --seed 6 --out ";
  ASSERT_EQ(RunPlanegrip(series + dir.File("whole"), dir).exit_code, 0);
  ASSERT_EQ(RunPlanegrip(series + dir.File("cut"), dir).exit_code, 0);
  std::string text = ReadText(dir.File("cut/runs.csv"));
  ASSERT_EQ(text.back(), '\n');
  const size_t last = text.rfind('\n', text.size() - 2);
  text.resize(last + 1 + (text.size() - last - 1) / 2);  // half of the last row, no newline
  dir.Write("cut/runs.csv", text);
  const Outcome resumed = RunPlanegrip("trials --resume " + dir.File("cut"), dir);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("torn row"), std::string::npos) << resumed.output;
  EXPECT_EQ(ResultsOf(dir.File("cut/runs.csv")), ResultsOf(dir.File("whole/runs.csv")));
}

// A write that fails mid-series (runs.csv on a full device: /dev/full answers every write with
// ENOSPC) ends the series cleanly: exit 2 naming the file and --resume, never an abort; what
// was written stays whole and the series resumes from it once space is back.
TEST(PlanegripTrials, AWriteErrorMidSeriesEndsItCleanlyAndItResumes) {
  testing::TempDir dir;
  const std::string scene = std::string(PLANEGRIP_SOURCE_DIR) + "/config/scenes/paper_box.yaml";
  const std::string series = "trials --scene " + scene + " --runs 4 --seed 7 --jobs 2 --out ";
  ASSERT_EQ(RunPlanegrip(series + dir.File("whole"), dir).exit_code, 0);
  const std::string command = std::string(PLANEGRIP_BINARY) + " " + series + dir.File("s") + " > " +
                              dir.File("s.log") + " 2>&1; echo $? > " + dir.File("code") +
                              " & echo $! > " + dir.File("pid");
  ASSERT_EQ(std::system(command.c_str()), 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(900);
  while (Rows(dir.File("s/runs.csv")) < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::filesystem::rename(dir.File("s/runs.csv"), dir.File("kept.csv"));
  std::filesystem::create_symlink("/dev/full", dir.File("s/runs.csv"));
  while (!std::filesystem::exists(dir.File("code")) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::string log = ReadText(dir.File("s.log"));
  const int code = std::stoi(ReadText(dir.File("code")));
  if (Rows(dir.File("kept.csv")) < 4) {  // the series was still running when the disk filled
    EXPECT_EQ(code, 2) << log;
    EXPECT_NE(log.find("runs.csv: write error"), std::string::npos) << log;
    EXPECT_NE(log.find("--resume"), std::string::npos) << log;
    EXPECT_EQ(log.find("terminate"), std::string::npos) << log;
  }
  // Space again: the rows kept, and the rest resumed, make the whole series.
  std::filesystem::remove(dir.File("s/runs.csv"));
  std::filesystem::rename(dir.File("kept.csv"), dir.File("s/runs.csv"));
  const Outcome resumed = RunPlanegrip("trials --resume " + dir.File("s"), dir);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(ResultsOf(dir.File("s/runs.csv")), ResultsOf(dir.File("whole/runs.csv")));
}

// An object standing on the robot's start is no scene to plan in: every command that reads a
// scene with a robot refuses it by file, exit 2.
TEST(PlanegripScenes, AnObjectOnTheRobotsStartIsRefusedByEveryCommand) {
  testing::TempDir dir;
  const std::string scene =
      dir.Write("on_robot.yaml", "object: {shape: box, position_m: [0.1, 0.0]}\n");
  for (const std::string& command :
       {"plan-views --scene " + scene, "plan-grip --scene " + scene + " --faces all --from 0,0,0",
        "mission --scene " + scene + " --out " + dir.File("m"),
        "trials --scene " + scene + " --runs 1 --out " + dir.File("t")}) {
    const Outcome out = RunPlanegrip(command, dir);
    EXPECT_EQ(out.exit_code, 2) << command << "\n" << out.output;
    EXPECT_NE(out.output.find("on_robot.yaml: the object stands on the robot's start"),
              std::string::npos)
        << command << "\n"
        << out.output;
  }
}

}  // namespace
}  // namespace planegrip
