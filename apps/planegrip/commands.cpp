#include "commands.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "planegrip/core/error.hpp"
#include "planegrip/core/polygon.hpp"
#include "planegrip/io/figures.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/mission_writers.hpp"
#include "planegrip/io/pcd_reader.hpp"
#include "planegrip/io/plan_writers.hpp"
#include "planegrip/io/plane_writers.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/robot_loader.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/io/segcomp_reader.hpp"
#include "planegrip/io/trial_io.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/mission/mission.hpp"
#include "planegrip/mission/trials.hpp"
#include "planegrip/perception/plane_detector.hpp"
#include "planegrip/perception/segmentation_score.hpp"
#include "planegrip/planning/grip_planner.hpp"
#include "planegrip/planning/observation_planner.hpp"
#include "planegrip/sim/grip_physics.hpp"
#include "planegrip/sim/scene.hpp"
#include "planegrip/sim/sim_robot.hpp"
#include "planegrip/trials/series.hpp"

namespace planegrip::app {
namespace {

namespace fs = std::filesystem;
constexpr double kRadToDeg = 180.0 / M_PI;

std::string Extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext;
}

// A comma-separated list of `count` finite numbers (an option's value), or InputError
// naming the option and saying what it should hold.
std::vector<double> ParseNumbers(const std::string& text, const std::string& option, size_t count,
                                 const std::string& expected) {
  std::vector<double> values;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(option + ": '" + item + "' is not a number");
    }
  }
  if (values.size() != count) throw InputError(option + ": expected " + expected);
  return values;
}

sensor::PinholeCamera ParseIntrinsics(const std::string& text, int width, int height) {
  const std::vector<double> v = ParseNumbers(text, "--intrinsics", 4, "fx,fy,cx,cy (four numbers)");
  sensor::PinholeCamera camera{width, height, v[0], v[1], v[2], v[3]};
  sensor::ValidateCamera(camera, "--intrinsics");
  return camera;
}

// "x_m,y_m,yaw_deg" as a pose.
Pose2 ParsePose(const std::string& text, const std::string& option) {
  const std::vector<double> v = ParseNumbers(text, option, 3, "x_m,y_m,yaw_deg (three numbers)");
  // The same bounds as a scene's robot start (docs/scenes.md).
  if (std::abs(v[0]) > 100.0 || std::abs(v[1]) > 100.0 || std::abs(v[2]) > 360.0) {
    throw InputError(option + ": '" + text +
                     "' must be within 100 m of the origin and 360 deg of yaw");
  }
  return {{v[0], v[1]}, v[2] * M_PI / 180.0};
}

// One input frame: a depth image with its camera (back-projected on every run, as a robot
// would), or an organized cloud read directly.
struct Frame {
  bool from_depth = false;
  sensor::DepthImage depth;
  sensor::PinholeCamera camera;
  double depth_scale_m = 0.001;
  sensor::OrganizedCloud cloud;
  perception::PlaneDetectorConfig detector;
};

Frame LoadFrame(const DetectOptions& options) {
  Frame frame;
  const std::string ext = Extension(options.input);
  std::string preset = options.preset;
  if (ext == ".png") {
    frame.from_depth = true;
    frame.depth = io::ReadDepthPng(options.input);
    if (preset.empty()) preset = "paper";
    frame.detector = perception::DetectorPreset(preset);
    if (!options.camera_file.empty()) {
      const sensor::DepthSensorConfig sensor = io::LoadDepthSensorConfig(options.camera_file);
      frame.camera = sensor.camera;
      frame.depth_scale_m = sensor.depth_scale_m;
      if (sensor.has_noise) frame.detector.noise = sensor.noise;
    } else if (!options.intrinsics.empty()) {
      frame.camera = ParseIntrinsics(options.intrinsics, frame.depth.width, frame.depth.height);
    } else {
      throw InputError(options.input +
                       ": a PNG depth image needs --camera FILE or --intrinsics fx,fy,cx,cy");
    }
    if (options.depth_scale_m > 0.0) frame.depth_scale_m = options.depth_scale_m;
    if (frame.camera.width_px != frame.depth.width ||
        frame.camera.height_px != frame.depth.height) {
      throw InputError(options.input + ": image is " + std::to_string(frame.depth.width) + " x " +
                       std::to_string(frame.depth.height) + " but the camera is " +
                       std::to_string(frame.camera.width_px) + " x " +
                       std::to_string(frame.camera.height_px));
    }
    sensor::BackProject(frame.depth, frame.camera, frame.depth_scale_m, &frame.cloud);
  } else if (ext == ".pcd") {
    frame.cloud = io::ReadOrganizedPcd(options.input);
    if (preset.empty()) preset = "kinect";
    frame.detector = perception::DetectorPreset(preset);
  } else if (ext == ".range") {
    frame.cloud = io::ReadSegCompRange(options.input);
    if (preset.empty()) preset = "segcomp-abw";
    frame.detector = perception::DetectorPreset(preset);
  } else {
    throw InputError(options.input + ": unknown input type '" + ext +
                     "' (expected .png, .pcd or .range)");
  }
  if (!options.detector_file.empty()) {
    frame.detector = io::LoadDetectorConfig(options.detector_file, frame.detector);
  }
  return frame;
}

void MakeDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir + ": cannot create the output directory (" + ec.message() + ")");
  }
}

// An exclusive lock on a series' directory for as long as it runs (flock on .trials.lock,
// released when the process ends however it ends): a second trials on the same --out is
// refused by name, not mixed in.
class SeriesLock {
 public:
  explicit SeriesLock(const std::string& dir) {
    const std::string path = (fs::path(dir) / ".trials.lock").string();
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw InputError(path + ": cannot create the series' lock (" + strerror(errno) + ")");
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      close(fd_);
      throw InputError(dir +
                       ": another planegrip trials is writing this series; wait for it, or "
                       "give another --out");
    }
  }
  ~SeriesLock() { close(fd_); }
  SeriesLock(const SeriesLock&) = delete;
  SeriesLock& operator=(const SeriesLock&) = delete;

 private:
  int fd_ = -1;
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

int RunDetect(const DetectOptions& options) {
  Frame frame = LoadFrame(options);
  MakeDirectory(options.out_dir);
  perception::PlaneDetector detector(frame.detector);
  perception::PlaneDetection detection;
  std::vector<double> times_ms;
  for (int run = 0; run < options.repeat; ++run) {
    const auto start = std::chrono::steady_clock::now();
    if (frame.from_depth) {
      sensor::BackProject(frame.depth, frame.camera, frame.depth_scale_m, &frame.cloud);
    }
    detector.Detect(frame.cloud, &detection);
    const auto stop = std::chrono::steady_clock::now();
    times_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
  }
  const double runtime_ms = Median(times_ms);

  nlohmann::json json = io::PlanesToJson(detection);
  json["runtime_ms"] = runtime_ms;
  json["runs"] = options.repeat;
  json["input"] = options.input;
  const fs::path out(options.out_dir);
  io::WriteJson((out / "planes.json").string(), json);
  io::WriteGray16Png((out / "labels.png").string(), detection.width, detection.height,
                     detection.labels);
  io::WriteRgbPng((out / "overlay.png").string(), detection.width, detection.height,
                  io::RenderOverlay(frame.cloud, detection));
  io::WritePlanesPly((out / "planes.ply").string(), frame.cloud, detection);

  std::printf("%s: %d x %d, %d valid pixels, %d planar cells of %d\n", options.input.c_str(),
              detection.width, detection.height, detection.valid_pixels, detection.planar_cells,
              detection.cells);
  std::printf("%zu planes (%s) in %.3f ms (median of %d)\n", detection.planes.size(),
              perception::to_string(detection.status).c_str(), runtime_ms, options.repeat);
  for (size_t k = 0; k < detection.planes.size() && k < 12; ++k) {
    const perception::DetectedPlane& p = detection.planes[k];
    std::printf("  %2zu  n = (%+.3f %+.3f %+.3f)  d = %.3f m  %6d px  %.4f m^2  rms %.1f mm\n",
                k + 1, p.plane.normal.x(), p.plane.normal.y(), p.plane.normal.z(), p.plane.offset_m,
                p.pixels, p.area_m2, 1e3 * p.rms_m);
  }
  if (detection.planes.size() > 12) std::printf("  ... %zu more\n", detection.planes.size() - 12);
  std::printf("wrote %s/{planes.json, labels.png, overlay.png, planes.ply}\n",
              options.out_dir.c_str());
  return 0;
}

int RunEvalSegComp(const EvalSegCompOptions& options) {
  if (!fs::is_directory(options.dir)) throw InputError(options.dir + ": not a directory");
  std::vector<std::pair<int, std::string>> images;
  for (const auto& entry : fs::directory_iterator(options.dir)) {
    const std::string path = entry.path().string();
    if (Extension(path) != ".range") continue;
    const int number = io::SegCompImageNumber(path);
    if (number < 0) continue;
    fs::path truth = entry.path();
    truth.replace_extension(".gt-seg");
    if (fs::exists(truth)) images.emplace_back(number, entry.path().stem().string());
  }
  std::sort(images.begin(), images.end());
  if (images.empty()) {
    throw InputError(options.dir + ": no abw.test.N.range with an abw.test.N.gt-seg beside it");
  }
  perception::PlaneDetectorConfig config = perception::DetectorPreset(options.preset);
  if (!options.detector_file.empty())
    config = io::LoadDetectorConfig(options.detector_file, config);
  perception::PlaneDetector detector(config);
  perception::PlaneDetection detection;

  nlohmann::json per_image = nlohmann::json::array();
  std::vector<double> pair_errors_deg;  // every correct pair of every image
  // Correct detections by ground-truth region size (pixels): where the misses are.
  const int kBucketEdges[] = {250, 500, 1000, 2000, 5000};
  constexpr int kBuckets = 6;
  int bucket_regions[kBuckets] = {0}, bucket_correct[kBuckets] = {0};
  double sums[8] = {
      0};  // truth, correct, orientation, over, under, missed, noise, images w/ orient
  std::printf("%-12s %6s %8s %10s %6s %6s %7s %6s\n", "image", "GT", "correct", "orient_deg",
              "over", "under", "missed", "noise");
  for (size_t k = 0; k < images.size(); ++k) {
    const std::string base = (fs::path(options.dir) / images[k].second).string();
    std::fprintf(stderr, "\r[%zu/%zu] %s   ", k + 1, images.size(), images[k].second.c_str());
    std::fflush(stderr);
    const sensor::OrganizedCloud cloud = io::ReadSegCompRange(base + ".range");
    const io::SunRaster truth = io::ReadSunRaster(base + ".gt-seg");
    if (truth.width != cloud.width || truth.height != cloud.height) {
      throw InputError(base + ".gt-seg: size differs from the range image");
    }
    detector.Detect(cloud, &detection);
    const perception::SegmentationScore s =
        perception::ScoreDetection(detection, cloud, truth.pixels, options.tolerance);
    const double orientation_deg = s.orientation_error_rad * kRadToDeg;
    std::fprintf(stderr, "\r");
    std::printf("%-12s %6d %8d %10.2f %6d %6d %7d %6d\n", images[k].second.c_str(), s.truth_regions,
                s.correct, orientation_deg, s.over, s.under, s.missed, s.noise);
    sums[0] += s.truth_regions, sums[1] += s.correct, sums[3] += s.over, sums[4] += s.under;
    sums[5] += s.missed, sums[6] += s.noise;
    if (s.correct > 0) sums[2] += orientation_deg, sums[7] += 1;
    for (double e : s.pair_orientation_errors_rad) pair_errors_deg.push_back(e * kRadToDeg);
    for (const auto& region : s.truth) {
      int b = 0;
      while (b < kBuckets - 1 && region.pixels >= kBucketEdges[b]) ++b;
      ++bucket_regions[b];
      bucket_correct[b] += region.correct;
    }
    per_image.push_back({{"image", images[k].second},
                         {"truth_regions", s.truth_regions},
                         {"machine_regions", s.machine_regions},
                         {"correct", s.correct},
                         {"orientation_error_deg", orientation_deg},
                         {"over", s.over},
                         {"under", s.under},
                         {"missed", s.missed},
                         {"noise", s.noise}});
  }
  const double n = static_cast<double>(images.size());
  const double orientation = sums[7] > 0 ? sums[2] / sums[7] : 0.0;
  const double correct_fraction = sums[0] > 0 ? sums[1] / sums[0] : 0.0;
  std::printf("%-12s %6.1f %8.1f %10.2f %6.2f %6.2f %7.2f %6.2f\n", "mean", sums[0] / n,
              sums[1] / n, orientation, sums[3] / n, sums[4] / n, sums[5] / n, sums[6] / n);
  const double median_orientation = pair_errors_deg.empty() ? 0.0 : Median(pair_errors_deg);
  std::printf("correct detections: %.1f %% of %d ground-truth regions at T = %.2f\n",
              100.0 * correct_fraction, static_cast<int>(sums[0]), options.tolerance);
  std::printf("orientation error over %zu correct pairs: median %.2f deg (mean per image %.2f)\n",
              pair_errors_deg.size(), median_orientation, orientation);
  nlohmann::json by_size = nlohmann::json::array();
  std::printf("correct by ground-truth region size:");
  for (int b = 0; b < kBuckets; ++b) {
    const std::string range =
        b == 0 ? "<" + std::to_string(kBucketEdges[0])
        : b == kBuckets - 1
            ? ">=" + std::to_string(kBucketEdges[kBuckets - 2])
            : std::to_string(kBucketEdges[b - 1]) + "-" + std::to_string(kBucketEdges[b]);
    std::printf("  %s px: %d/%d", range.c_str(), bucket_correct[b], bucket_regions[b]);
    by_size.push_back(
        {{"pixels", range}, {"regions", bucket_regions[b]}, {"correct", bucket_correct[b]}});
  }
  std::printf("\n");
  if (!options.json_file.empty()) {
    nlohmann::json json = {{"correct_by_region_size", by_size},
                           {"tolerance", options.tolerance},
                           {"images", per_image},
                           {"mean",
                            {{"truth_regions", sums[0] / n},
                             {"correct", sums[1] / n},
                             {"orientation_error_deg", orientation},
                             {"over", sums[3] / n},
                             {"under", sums[4] / n},
                             {"missed", sums[5] / n},
                             {"noise", sums[6] / n}}},
                           {"correct_fraction", correct_fraction},
                           {"median_pair_orientation_error_deg", median_orientation}};
    io::WriteJson(options.json_file, json);
  }
  return 0;
}

int RunConfigDump(const ConfigDumpOptions& options) {
  std::fputs(io::DetectorConfigToYaml(perception::DetectorPreset(options.preset)).c_str(), stdout);
  return 0;
}

int RunPlanViews(const PlanViewsOptions& options) {
  const sim::Scene scene = io::LoadScene(options.scene_file);
  // The first view from the start pose; the true front face stands in for the one the
  // mission will estimate from its planes.
  const sim::FrontExtent front = sim::TrueFrontExtent(scene.object, scene.robot_start);
  planning::ObjectExtent extent{front.l_W, front.r_W, front.top_z_m, front.bottom_z_m};
  planning::ObservationPlannerConfig config;  // the paper's field of view, m and phi
  const kinematics::RobotModel robot = io::LoadRobotModel(options.robot_file);
  sim::CheckSceneAgainstRobot(scene, robot, options.scene_file);
  const kinematics::SensorMount mount = kinematics::SensorMountOf(robot);
  config.sensor_forward_m = mount.forward_m;
  config.sensor_height_m = mount.height_m;
  config.sensor_pitch_rad = mount.pitch_rad;
  if (!options.camera_file.empty()) {  // else the paper's 2 x 31 deg by 45 deg
    const sensor::PinholeCamera camera = io::LoadDepthSensorConfig(options.camera_file).camera;
    config.half_horizontal_fov_rad = sensor::HalfHorizontalFov(camera);
    config.vertical_fov_rad = 2.0 * std::atan(0.5 * camera.height_px / camera.fy_px);
  }
  const planning::ObservationPlan plan = planning::PlanObservations(extent, config);
  const auto mm = [](double m) { return 1e3 * m; };
  std::printf(
      "scene %s: front face from (%.1f, %.1f) to (%.1f, %.1f) mm, W = %.1f mm, "
      "H_o = %.1f mm\n",
      scene.name.c_str(), mm(extent.r_W.x()), mm(extent.r_W.y()), mm(extent.l_W.x()),
      mm(extent.l_W.y()), mm(plan.width_m), mm(plan.height_m));
  std::printf("status: %s%s%s\n", planning::to_string(plan.status).c_str(),
              plan.message.empty() ? "" : ": ", plan.message.c_str());
  if (plan.status == planning::ObservationStatus::kOk ||
      plan.status == planning::ObservationStatus::kViewCheckFailed) {
    std::printf(
        "D_b = %.1f mm, D_h = %.1f mm, D_t = %s, D = %.1f mm%s\n", mm(plan.d_b_m), mm(plan.d_h_m),
        std::isinf(plan.d_t_m) ? "infinite" : (std::to_string(mm(plan.d_t_m)) + " mm").c_str(),
        mm(plan.d_m), plan.fallback ? " (fallback (D_b + D_h) / 2)" : "");
    std::printf("P = (%.1f, %.1f) mm at %.1f deg, Q = (%.1f, %.1f) mm at %.1f deg\n",
                mm(plan.right.position_m.x()), mm(plan.right.position_m.y()),
                plan.right.yaw_rad * kRadToDeg, mm(plan.left.position_m.x()),
                mm(plan.left.position_m.y()), plan.left.yaw_rad * kRadToDeg);
  }
  if (!options.json_file.empty()) {
    nlohmann::json json = io::ObservationPlanToJson(plan);
    json["scene"] = scene.name;
    io::WriteJson(options.json_file, json);
  }
  if (!options.figure_prefix.empty()) {
    io::DrawObservationFigure(options.figure_prefix, plan, sim::ObjectFootprint(scene.object),
                              scene.robot_start, robot, config);
    std::printf("wrote %s.png and %s.svg\n", options.figure_prefix.c_str(),
                options.figure_prefix.c_str());
  }
  return plan.status == planning::ObservationStatus::kOk ? 0 : 1;
}

int RunPlanGrip(const PlanGripOptions& options) {
  const kinematics::RobotModel robot = io::LoadRobotModel(options.robot_file);
  std::vector<planning::GripFace> faces;
  std::vector<Eigen::Vector2d> footprint;
  Pose2 X_WB;
  if (!options.scene_file.empty()) {
    const sim::Scene scene = io::LoadScene(options.scene_file);
    sim::CheckSceneAgainstRobot(scene, robot, options.scene_file);
    X_WB = ParsePose(options.from, "--from");
    // Faces are named as the robot saw them from its start (front faces it, left is +Y).
    std::vector<sim::SceneFace> all = sim::ObjectFaces(scene.object, scene.robot_start);
    std::vector<std::string> wanted;
    std::stringstream list(options.faces);
    for (std::string name; std::getline(list, name, ',');) wanted.push_back(name);
    if (wanted.empty() || std::find(wanted.begin(), wanted.end(), "") != wanted.end() ||
        options.faces.back() == ',') {
      throw InputError("--faces: '" + options.faces +
                       "' must list face names separated by commas (or all)");
    }
    std::vector<std::string> taken;
    for (const std::string& name : wanted) {
      const bool every = name == "all";
      if (std::find(taken.begin(), taken.end(), name) != taken.end()) {
        throw InputError("--faces: '" + name + "' is listed twice");
      }
      taken.push_back(name);
      bool found = false;
      for (const sim::SceneFace& f : all) {
        if (!every && f.name != name) continue;
        found = true;
        if (std::any_of(faces.begin(), faces.end(), [&](const auto& g) { return g.id == f.name; }))
          continue;  // "all" and a name
        faces.push_back(io::ToGripFace(f));
      }
      if (!found) {
        std::string names;
        for (const auto& f : all) names += (names.empty() ? "" : ", ") + f.name;
        throw InputError("--faces: the object has no face '" + name + "' (" + names + ", all)");
      }
    }
    footprint = sim::ObjectFootprint(scene.object);
  } else if (!options.planes_file.empty()) {
    X_WB = ParsePose(options.pose, "--pose");
    const Eigen::Isometry3d X_WC = kinematics::CameraPoseInWorld(robot, X_WB);  // the planes' frame
    std::vector<Eigen::Vector2d> outline;
    const std::vector<io::DetectedPlaneRecord> planes = io::ReadPlanesJson(options.planes_file);
    if (planes.size() > planning::kMaxGripFaces) {
      throw InputError(options.planes_file + ": " + std::to_string(planes.size()) +
                       " planes; plan-grip takes at most " +
                       std::to_string(planning::kMaxGripFaces) + " (the object's planes)");
    }
    for (size_t i = 0; i < planes.size(); ++i) {
      planning::GripFace face;
      face.id = std::to_string(i + 1);                   // the plane's label in labels.png
      face.normal_W = X_WC.linear() * planes[i].normal;  // towards the sensor: out of the object
      face.centre_W = X_WC * planes[i].centroid_m;
      for (const auto& h : planes[i].hull_m) face.hull_W.push_back(X_WC * h);
      face.area_m2 = planes[i].area_m2;
      // The floor (level, at z = 0) is not part of the object's outline.
      const bool floor = std::abs(face.normal_W.z()) > 0.9 && std::abs(face.centre_W.z()) < 0.02;
      if (!floor) {
        for (const auto& h : face.hull_W) outline.push_back(h.head<2>());
      }
      faces.push_back(face);
    }
    ConvexHull(&outline, &footprint);
  } else {
    throw InputError("plan-grip needs --scene with --faces and --from, or --planes with --pose");
  }
  const planning::GripPlan plan =
      planning::PlanGrip(faces, footprint, X_WB, robot, planning::GripPlannerConfig{});
  const auto mm = [](double m) { return 1e3 * m; };
  std::printf("%zu faces, %zu poses considered; status: %s%s%s\n", faces.size(),
              plan.candidates.size(), planning::to_string(plan.status).c_str(),
              plan.message.empty() ? "" : ": ", plan.message.c_str());
  // The reasons for the first few pairs left out, and how many more (all in --json): the
  // output stays short however many planes came in.
  constexpr size_t kReasonsShown = 10;
  for (size_t i = 0; i < plan.pairs_rejected.size() && i < kReasonsShown; ++i) {
    std::printf("  left out: %s\n", plan.pairs_rejected[i].c_str());
  }
  if (plan.pairs_rejected.size() > kReasonsShown) {
    std::printf("  ... and %zu more left out%s\n", plan.pairs_rejected.size() - kReasonsShown,
                options.json_file.empty() ? " (all in --json)" : "");
  }
  if (plan.status == planning::GripStatus::kOk) {
    int feasible = 0;
    for (const auto& c : plan.candidates) feasible += c.feasible;
    std::printf(
        "pair (%s, %s); %d feasible poses; R = (%.1f, %.1f) mm at %.1f deg, "
        "movement %.1f mm, turn %.1f deg\n",
        faces[plan.face_left].id.c_str(), faces[plan.face_right].id.c_str(), feasible,
        mm(plan.X_WR.position_m.x()), mm(plan.X_WR.position_m.y()), plan.X_WR.yaw_rad * kRadToDeg,
        mm(plan.movement_m), plan.turn_rad * kRadToDeg);
    for (const auto& [name, q] :
         {std::make_pair("left", plan.q_left), std::make_pair("right", plan.q_right)}) {
      std::printf("  %s arm: hip yaw %.1f, shoulder %.1f, elbow %.1f, wrist %.1f deg\n", name,
                  q[0] * kRadToDeg, q[1] * kRadToDeg, q[2] * kRadToDeg, q[3] * kRadToDeg);
    }
  }
  if (!options.json_file.empty()) io::WriteJson(options.json_file, io::GripPlanToJson(plan, faces));
  if (!options.figure_prefix.empty()) {
    io::DrawGripFigure(options.figure_prefix, plan, faces, footprint, X_WB, robot);
    std::printf("wrote %s.png and %s.svg\n", options.figure_prefix.c_str(),
                options.figure_prefix.c_str());
  }
  return plan.status == planning::GripStatus::kOk ? 0 : 1;
}

RunSetup LoadRunSetup(const std::string& scene_file, const std::string& robot_file) {
  RunSetup setup;
  setup.settings = io::LoadSceneSettings(scene_file);
  std::string robot = robot_file;
  if (robot.empty()) robot = setup.settings.robot_file;
  if (robot.empty()) robot = kDefaultRobotFile;
  setup.model = io::LoadRobotModel(robot);
  sim::CheckSceneAgainstRobot(setup.settings.scene, setup.model, scene_file);
  // The physics model, built once before anything runs: what MuJoCo refuses is found now,
  // with the scene named, not after the mission's views and planning.
  try {
    const sim::GripPhysics check(setup.settings.scene.object, setup.model,
                                 setup.settings.scene.robot_start, kinematics::StowedPosture(),
                                 setup.settings.physics);
  } catch (const InputError& e) {
    throw InputError(scene_file + " with " + robot +
                     ": the simulator cannot model this object and robot: " + e.what());
  }
  const std::string sensor =
      setup.settings.sensor_file.empty() ? kDefaultSensorFile : setup.settings.sensor_file;
  setup.sensor = io::LoadDepthSensorConfig(sensor);
  return setup;
}

// Everything a simulated mission writes into `out_dir` (report.json, the views, figures,
// fused planes, physics trace); returns the simulator's truth beside it.
io::MissionTruth WriteSimMissionOutputs(const std::string& out_dir,
                                        const mission::MissionReport& report,
                                        const sim::Scene& scene, const sim::SimRobot& robot,
                                        const kinematics::RobotModel& model,
                                        const sensor::DepthSensorConfig& sensor,
                                        const mission::MissionConfig& config) {
  // The simulator's truth beside the estimates.
  io::MissionTruth truth;
  const sim::FrontExtent front = sim::TrueFrontExtent(scene.object, scene.robot_start);
  truth.width_m = (front.l_W - front.r_W).norm();
  truth.height_m = front.top_z_m - front.bottom_z_m;
  truth.view_poses = robot.observed_from();
  truth.final_pose = robot.truth_after_move();
  truth.physics = &robot.physics();
  const fs::path out(out_dir);
  io::WriteWorldPlanesPly((out / "fused_planes.ply").string(), report.fused_planes);
  io::WriteJson((out / "report.json").string(), io::MissionReportToJson(report, truth));
  for (size_t i = 0; i < report.views.size(); ++i) {
    const auto& view = report.views[i];
    io::WriteGray16Png((out / ("view_" + view.name + "_depth.png")).string(), view.depth.width,
                       view.depth.height, view.depth.data);
    sensor::OrganizedCloud cloud;
    sensor::BackProject(view.depth, sensor.camera, sensor.depth_scale_m, &cloud);
    io::WriteRgbPng((out / ("view_" + view.name + "_overlay.png")).string(), view.depth.width,
                    view.depth.height, io::RenderOverlay(cloud, view.detection));
  }
  io::DrawObservationFigure((out / "views").string(), report.observation,
                            sim::ObjectFootprint(scene.object), scene.robot_start, model,
                            config.observation);
  if (report.grip.status == planning::GripStatus::kOk) {
    io::DrawGripFigure((out / "grip").string(), report.grip, report.grip_faces,
                       report.footprint.bound_W, report.views.back().pose_believed, model);
  }
  // The run from above (Figs. 11 and 12): believed against true poses, fused planes, carry.
  io::MissionFigure run_figure;
  run_figure.true_footprint_W = sim::ObjectFootprint(scene.object);
  for (int face : report.fused_estimate.faces) {
    std::vector<Eigen::Vector2d> outline, hull;
    for (const auto& h : report.fused_planes[face].hull_W) outline.push_back(h.head<2>());
    ConvexHull(&outline, &hull);
    run_figure.fused_outlines_W.push_back(hull);
  }
  run_figure.footprint_bound_W = report.footprint.bound_W;
  for (size_t i = 0; i < report.views.size() && i < truth.view_poses.size(); ++i) {
    run_figure.poses.push_back(
        {report.views[i].name, report.views[i].pose_believed, truth.view_poses[i]});
  }
  if (report.grip.status == planning::GripStatus::kOk) {
    run_figure.poses.push_back({"R", report.final_pose_believed, truth.final_pose});
  }
  for (const auto& sample : robot.physics().trace)
    run_figure.object_path_W.push_back(sample.object_W.head<2>());
  io::DrawMissionFigure((out / "run").string(), run_figure, model);
  if (!robot.physics().trace.empty()) {
    io::WritePhysicsTraceCsv((out / "physics.csv").string(), robot.physics());
  }
  return truth;
}

int RunMissionCommand(const MissionOptions& options) {
  if (!options.link.empty()) return RunMissionOverLink(options);
  if (options.scene_file.empty() || options.out_dir.empty()) {
    throw InputError("mission needs --scene FILE (or --link PATH) and --out DIR");
  }
  RunSetup setup = LoadRunSetup(options.scene_file, options.robot_file);
  setup.settings.slip = sim::ScaledSlip(setup.settings.slip, options.slip_scale);
  sim::Scene scene = setup.settings.scene;
  if (options.seed >= 0) scene.seed = static_cast<unsigned>(options.seed);
  const kinematics::RobotModel& model = setup.model;
  const sensor::DepthSensorConfig& sensor = setup.sensor;
  MakeDirectory(options.out_dir);
  sim::SimRobot robot(scene, model, sensor.camera, setup.settings.noise, setup.settings.slip,
                      setup.settings.physics);
  mission::MissionConfig config = setup.settings.mission;
  if (options.left_first) config.right_first = false;
  if (options.no_pose_correction) config.correct_poses = false;
  if (options.no_pregrip_view) config.pregrip.max_views = 0;
  std::printf("mission: scene %s, seed %u\n", scene.name.c_str(), scene.seed);
  config.on_phase = [](const mission::PhaseRecord& phase) {
    std::printf("  %-18s %7.2f ms  %s\n", phase.name.c_str(), phase.compute_ms, phase.note.c_str());
    std::fflush(stdout);
  };
  const mission::MissionReport report =
      mission::RunMission(&robot, model, sensor.camera, sensor.depth_scale_m, config);
  const io::MissionTruth truth =
      WriteSimMissionOutputs(options.out_dir, report, scene, robot, model, sensor, config);
  std::printf(
      "object: %.1f x %.1f mm from the first view (fused views: %.1f x %.1f), true "
      "%.1f x %.1f mm\n",
      1e3 * report.first_estimate.width_m, 1e3 * report.first_estimate.height_m,
      1e3 * report.fused_estimate.width_m, 1e3 * report.fused_estimate.height_m,
      1e3 * truth.width_m, 1e3 * truth.height_m);
  std::printf("end: %s (%s); computation %.1f ms\n", mission::to_string(report.state).c_str(),
              report.message.c_str(), report.compute_ms);
  if (report.grip.status == planning::GripStatus::kOk) {
    std::printf(
        "grip pose R planned (%.1f, %.1f) mm at %.1f deg, reached (true) (%.1f, %.1f) mm "
        "at %.1f deg\n",
        1e3 * report.grip.X_WR.position_m.x(), 1e3 * report.grip.X_WR.position_m.y(),
        report.grip.X_WR.yaw_rad * kRadToDeg, 1e3 * truth.final_pose.position_m.x(),
        1e3 * truth.final_pose.position_m.y(), truth.final_pose.yaw_rad * kRadToDeg);
  }
  if (!robot.physics().trace.empty()) {
    const sim::PhysicsResult& physics = robot.physics();
    std::printf(
        "physics: squeeze %.1f / %.1f N, object %.1f mm clear of the floor after the "
        "lift, carried %.2f m (lowest %.1f mm, moved in the hands %.1f mm)\n",
        physics.squeeze_force_left_n, physics.squeeze_force_right_n,
        1e3 * physics.clearance_after_lift_m, physics.carried_m,
        1e3 * physics.min_clearance_carry_m, 1e3 * physics.max_slip_m);
  }
  std::printf("arms: %s\n", report.arms_stowed ? "stowed" : "holding the object");
  // Only what this run wrote: no grip figure without a grip plan, no trace without physics.
  std::string written = "report.json, view_*_depth.png, view_*_overlay.png, views.png/svg, ";
  if (report.grip.status == planning::GripStatus::kOk) written += "grip.png/svg, ";
  written += "run.png/svg, fused_planes.ply";
  if (!robot.physics().trace.empty()) written += ", physics.csv";
  std::printf("wrote %s/{%s}\n", options.out_dir.c_str(), written.c_str());
  return report.state == mission::MissionState::kCarried ? 0 : 1;
}

namespace {

// The true faces of the scene's object as the robot at its start sees them (none for a
// polyhedron, whose faces have no names).
std::vector<mission::TrueFace> TrueFaces(const sim::Scene& scene) {
  std::vector<mission::TrueFace> faces;
  if (scene.object.shape == sim::ObjectShape::kPolyhedron) return faces;
  for (const sim::SceneFace& f : sim::ObjectFaces(scene.object, scene.robot_start)) {
    faces.push_back({f.name, f.normal_W, f.centre_W});
  }
  return faces;
}

// The series' outputs (trials::WriteSeriesOutputs) and what they say, printed.
void WriteTrialOutputs(const std::string& dir, std::vector<mission::TrialRecord> records,
                       const trials::SeriesSpec& series, bool interrupted = false) {
  const mission::TrialSummary summary =
      trials::WriteSeriesOutputs(dir, std::move(records), series, interrupted);
  std::printf("%d runs: %d reached the grip pose, %d gripped and carried\n", summary.runs,
              summary.reached_grip_pose, summary.successes);
  for (const auto& [state, count] : summary.terminal_states) {
    std::printf("  %-20s %d\n", state.c_str(), count);
  }
  std::printf(
      "width error %+.1f +- %.1f mm, height error %+.1f +- %.1f mm, "
      "at R %.1f +- %.1f mm, computation %.1f ms\n",
      summary.width_error_mm.mean, summary.width_error_mm.std, summary.height_error_mm.mean,
      summary.height_error_mm.std, summary.grip_position_error_mm.mean,
      summary.grip_position_error_mm.std, summary.compute_ms.mean);
  if (summary.friction_margin_deg.count > 0) {
    std::printf("friction margin of the chosen pairs %.1f +- %.1f deg (%d grip plans)\n",
                summary.friction_margin_deg.mean, summary.friction_margin_deg.std,
                summary.friction_margin_deg.count);
  }
  std::printf(
      "wrote %s/{runs.csv, summary.json, fig13_plane_centres.png/svg, fig14_positions.png/svg}\n",
      dir.c_str());
}

std::atomic<bool> g_trials_interrupted{false};
void OnTrialsSignal(int) { g_trials_interrupted = true; }

trials::SeriesSpec SpecOf(const TrialsOptions& o) {
  trials::SeriesSpec spec;
  spec.scene_file = o.scene_file;
  spec.runs = o.runs;
  spec.seed = o.seed;
  spec.shard = o.shard;
  spec.robot_file = o.robot_file;
  spec.over_link = o.over_link;
  spec.link_faults = o.link_faults;
  spec.slip_scale = o.slip_scale;
  spec.pose_correction = !o.no_pose_correction;
  spec.pregrip_view = !o.no_pregrip_view;
  return spec;
}

}  // namespace

int RunTrials(const TrialsOptions& given) {
  const bool resuming = !given.resume_dir.empty();
  // A resumed series is what its series.json says; the rest of the options are the caller's.
  const trials::SeriesSpec spec =
      resuming ? trials::ReadSeriesJson(given.resume_dir) : SpecOf(given);
  const std::string out_dir = resuming ? given.resume_dir : given.out_dir;
  if (spec.scene_file.empty() || spec.runs <= 0 || out_dir.empty()) {
    throw InputError("trials needs --scene FILE, --runs N and --out DIR (or --resume DIR)");
  }
  const trials::Shard shard = trials::ParseShard(spec.shard);
  if (resuming && trials::SceneFingerprint(spec.scene_file) != spec.scene_fnv1a) {
    throw InputError(spec.scene_file + ": changed since the series in " + given.resume_dir +
                     " began; resume needs the same scene");
  }
  RunSetup setup = LoadRunSetup(spec.scene_file, spec.robot_file);
  // --slip-scale: every slip sigma of the scene's (or the default) slip times K.
  setup.settings.slip = sim::ScaledSlip(setup.settings.slip, spec.slip_scale);
  if (!spec.pose_correction) setup.settings.mission.correct_poses = false;
  if (!spec.pregrip_view) setup.settings.mission.pregrip.max_views = 0;
  const sim::Scene& base = setup.settings.scene;
  const kinematics::RobotModel& model = setup.model;
  const sensor::DepthSensorConfig& sensor = setup.sensor;
  // Writable (a read-only --resume stops here, before any run), and this series' alone.
  io::MakeWritableDirectory(out_dir);
  const SeriesLock lock(out_dir);
  const sim::FrontExtent front = sim::TrueFrontExtent(base.object, base.robot_start);
  const double true_width = (front.l_W - front.r_W).norm();
  const double true_height = front.top_z_m - front.bottom_z_m;
  const std::vector<mission::TrueFace> true_faces = TrueFaces(base);
  const std::vector<int> all_runs = mission::ShardRuns(spec.runs, shard.index, shard.count);
  const sim::LinkFaults faults = ParseLinkFaults(spec.link_faults);
  // Nothing lost: runs.csv gets each run as it ends (written now, so that an unwritable
  // directory stops the series before its first run); --resume keeps the runs there.
  const std::string runs_csv = (fs::path(out_dir) / "runs.csv").string();
  std::vector<mission::TrialRecord> records;
  if (resuming && fs::exists(runs_csv)) {
    if (io::DropTornLastRow(runs_csv)) {
      std::printf(
          "trials: %s ended in a torn row (a write cut short); dropped, its run runs again\n",
          runs_csv.c_str());
    }
    records = io::ReadRunsCsv(runs_csv);
  } else {
    trials::WriteSeriesJson(out_dir, spec);
    io::WriteRunsCsv(runs_csv, {});
  }
  std::vector<int> runs;
  for (int run : all_runs) {
    if (std::none_of(records.begin(), records.end(), [&](const auto& r) { return r.run == run; }))
      runs.push_back(run);
  }
  if (resuming) {
    std::printf("trials: resuming %s: %zu runs done, %zu to go\n", out_dir.c_str(), records.size(),
                runs.size());
  }
  g_trials_interrupted = false;
  std::signal(SIGINT, OnTrialsSignal);
  std::signal(SIGTERM, OnTrialsSignal);
  std::atomic<uint64_t> link_dropped{0}, link_retries{0}, wire_dropped{0}, wire_corrupted{0};
  // One run: its own scene seed and robot, nothing shared with the others, so that runs in
  // parallel give what they give one by one.
  const auto run_one = [&](int run) {
    sim::Scene scene = base;
    scene.seed = mission::TrialSeed(static_cast<unsigned>(spec.seed), run);
    mission::MissionReport report;
    mission::TrialTruth truth;
    truth.width_m = true_width;
    truth.height_m = true_height;
    truth.faces = true_faces;
    if (spec.over_link) {
      const OverLinkRun link_run = RunMissionOverPty(setup, scene, setup.settings.mission, faults);
      report = link_run.report;
      truth.view_poses = link_run.truth.observed_from;
      truth.grip_pose = link_run.truth.truth_after_move;
      truth.carried = link_run.truth.physics.carried;
      truth.lift_clearance_m = link_run.truth.physics.clearance_after_lift_m;
      truth.squeeze_force_n = 0.5 * (link_run.truth.physics.squeeze_force_left_n +
                                     link_run.truth.physics.squeeze_force_right_n);
      link_dropped +=
          link_run.counters.frames_dropped + link_run.counters.controller_frames_dropped;
      link_retries += link_run.counters.commands_retried;
      wire_dropped += link_run.truth.frames_dropped_on_wire;
      wire_corrupted += link_run.truth.frames_corrupted_on_wire;
    } else {
      sim::SimRobot robot(scene, model, sensor.camera, setup.settings.noise, setup.settings.slip,
                          setup.settings.physics);
      report = mission::RunMission(&robot, model, sensor.camera, sensor.depth_scale_m,
                                   setup.settings.mission);
      truth.view_poses = robot.observed_from();
      truth.grip_pose = robot.truth_after_move();
      const sim::PhysicsResult& judged = robot.physics();
      truth.carried = judged.carried;
      truth.lift_clearance_m = judged.clearance_after_lift_m;
      truth.squeeze_force_n = 0.5 * (judged.squeeze_force_left_n + judged.squeeze_force_right_n);
    }
    return mission::MakeTrialRecord(run, scene.seed, report, truth);
  };
  // runs.csv gets the runs in order whatever --jobs (trials::RunPool). The link's real-time
  // missions run one at a time. A signal: no run starts, those under way end and are kept.
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const size_t jobs = spec.over_link ? 1 : static_cast<size_t>(given.jobs > 0 ? given.jobs : cores);
  const trials::PoolResult pool = trials::RunPool(
      runs, jobs, run_one,
      [&](const mission::TrialRecord& record) {
        io::AppendRunsCsv(runs_csv, record);
        records.push_back(record);
      },
      g_trials_interrupted,
      [](size_t ended, size_t total) {  // the progress bar counts every run that ended
        const int width = 40, done = static_cast<int>(width * ended / total);
        std::fprintf(stderr, "\r[%s%s] %zu/%zu", std::string(done, '#').c_str(),
                     std::string(width - done, ' ').c_str(), ended, total);
      });
  if (!pool.failure.empty() && !pool.failure_is_input) throw std::runtime_error(pool.failure);
  if (!pool.failure.empty()) {
    // What runs.csv holds is whole; the series resumes from it once the cause is mended.
    throw InputError(pool.failure + "; " + std::to_string(pool.kept) +
                     " runs of this start kept, " +
                     "complete the series with planegrip trials --resume " + out_dir);
  }
  std::fprintf(stderr, "\n");
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const bool interrupted = g_trials_interrupted;
  WriteTrialOutputs(out_dir, records, spec, interrupted);
  if (interrupted) {
    std::printf(
        "trials: interrupted after %zu of %zu runs; complete them with "
        "planegrip trials --resume %s\n",
        records.size(), all_runs.size(), out_dir.c_str());
    return 1;
  }
  if (spec.over_link) {
    std::printf(
        "over the link: %llu frames lost and %llu corrupted on the wire; %llu frames "
        "dropped by the decoders (none acted on), %llu commands resent\n",
        static_cast<unsigned long long>(wire_dropped.load()),
        static_cast<unsigned long long>(wire_corrupted.load()),
        static_cast<unsigned long long>(link_dropped.load()),
        static_cast<unsigned long long>(link_retries.load()));
  }
  return 0;
}

int RunTrialsMerge(const TrialsMergeOptions& options) {
  trials::MergedSeries merged = trials::MergeShards(options.dirs);
  MakeDirectory(options.out_dir);
  WriteTrialOutputs(options.out_dir, std::move(merged.records), merged.spec);
  return 0;
}

}  // namespace planegrip::app
