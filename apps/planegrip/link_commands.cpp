// The commands of the serial link: the controller emulator, the mission over the link, and
// one in-process mission over a pty pair (for trials).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "planegrip/core/error.hpp"
#include "planegrip/hw/serve.hpp"
#include "planegrip/io/file_bytes.hpp"
#include "planegrip/io/mission_writers.hpp"
#include "planegrip/io/plane_writers.hpp"
#include "planegrip/io/png_io.hpp"
#include "planegrip/io/robot_loader.hpp"

namespace planegrip::app {

nlohmann::json PoseJson(const Pose2& p) {
  return {
      {"x_m", p.position_m.x()}, {"y_m", p.position_m.y()}, {"yaw_deg", p.yaw_rad * 180 / M_PI}};
}

namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

nlohmann::json TruthJson(const sim::EmulatorTruth& t) {
  nlohmann::json views = nlohmann::json::array(), trips = nlohmann::json::array();
  for (const Pose2& p : t.observed_from) views.push_back(PoseJson(p));
  for (const auto& trip : t.watchdog_trips) {
    trips.push_back({{"time_s", trip.time_s},
                     {"last_valid_frame_s", trip.last_valid_frame_s},
                     {"after_last_frame_ms", 1e3 * (trip.time_s - trip.last_valid_frame_s)}});
  }
  return {{"view_poses_true", views},
          {"pose_after_last_move", PoseJson(t.truth_after_move)},
          {"final_pose", PoseJson(t.final_truth)},
          {"physics",
           {{"lifted", t.physics.lifted},
            {"carry_started", t.physics.carry_started},
            {"carried", t.physics.carried},
            {"failure", t.physics.failure},
            {"failure_time_s", t.physics.failure_time_s},
            {"sim_time_s", t.physics.sim_time_s},
            {"clearance_after_lift_m", t.physics.clearance_after_lift_m},
            {"min_clearance_carry_m", t.physics.min_clearance_carry_m},
            {"max_slip_m", t.physics.max_slip_m},
            {"carried_m", t.physics.carried_m}}},
          {"watchdog_trips", trips},
          {"emergency_stopped", t.emergency_stopped},
          {"controller_frames",
           {{"valid", t.controller_frames.frames}, {"dropped", t.controller_frames.dropped()}}},
          {"wire",
           {{"frames_dropped", t.frames_dropped_on_wire},
            {"frames_corrupted", t.frames_corrupted_on_wire}}}};
}

nlohmann::json CountersJson(const hw::LinkCounters& c) {
  return {{"setpoints_sent", c.setpoints_sent},
          {"telemetry_received", c.telemetry_received},
          {"commands_retried", c.commands_retried},
          {"frames_dropped_by_host", c.frames_dropped},
          {"frames_dropped_by_controller", c.controller_frames_dropped},
          {"watchdog_trips", c.watchdog_trips}};
}

mission::MissionConfig Printing(mission::MissionConfig config) {
  config.on_phase = [](const mission::PhaseRecord& phase) {
    std::printf("  %-18s %7.2f ms  %s\n", phase.name.c_str(), phase.compute_ms, phase.note.c_str());
    std::fflush(stdout);
  };
  return config;
}

}  // namespace

sim::LinkFaults ParseLinkFaults(const std::string& text) {
  sim::LinkFaults faults;
  std::stringstream parts(text);
  for (std::string part; std::getline(parts, part, ',');) {
    const size_t eq = part.find('=');
    const std::string key = part.substr(0, eq);
    double value = 0.0;
    try {
      size_t used = 0;
      if (eq == std::string::npos) throw std::invalid_argument("");
      value = std::stod(part.substr(eq + 1), &used);
      if (used != part.size() - eq - 1) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw InputError("--link-faults: '" + part + "' is not key=number");
    }
    if (key == "corrupt") {
      faults.corrupt_rate = value;
    } else if (key == "drop") {
      faults.drop_rate = value;
    } else if (key == "latency_ms") {
      faults.latency_ms = value;
    } else if (key == "cut_after_s") {
      faults.cut_after_s = value;
    } else if (key == "cut_in_carry_s") {
      faults.cut_in_carry_s = value;
    } else {
      throw InputError("--link-faults: unknown fault '" + key +
                       "' (corrupt, drop, latency_ms, cut_after_s, cut_in_carry_s)");
    }
  }
  sim::ValidateFaults(faults);
  return faults;
}

OverLinkRun RunMissionOverPty(const RunSetup& setup, const sim::Scene& scene,
                              const mission::MissionConfig& config, const sim::LinkFaults& faults) {
  const sensor::DepthSensorConfig& sensor = setup.sensor;
  sim::Emulator emulator(scene, setup.model, sensor.camera, setup.settings.noise,
                         setup.settings.slip, setup.settings.physics, faults);
  const hw::PtyPair pty = hw::OpenPty();
  OverLinkRun run;
  {
    hw::SerialPort master(pty.master_fd);
    std::atomic<bool> stop{false};
    std::thread device([&] {
      hw::ServeInRealTime(
          &master, emulator.control_period_s(),
          [&](const uint8_t* in, size_t n, double now, std::vector<uint8_t>* out) {
            emulator.Step(in, n, now, out);
          },
          stop);
    });
    {
      hw::LinkRobot robot(
          std::make_unique<hw::SerialPort>(pty.slave_path, 460800),
          [&] { return emulator.Frame(); }, setup.model);
      if (robot.Connect()) {
        run.report =
            mission::RunMission(&robot, setup.model, sensor.camera, sensor.depth_scale_m, config);
      } else {
        run.report.state = mission::MissionState::kLinkLost;
        run.report.message = robot.message();
      }
      run.counters = robot.counters();
    }
    stop = true;
    device.join();
  }
  close(pty.slave_fd);
  run.truth = emulator.Truth();
  return run;
}

// Hardware in the loop: the firmware runs the controller; here the simulated robot answers
// its drivers over the plant link, one SENSE for each ACTUATE, and the camera is served.
int RunPlant(const EmulatorOptions& options, const RunSetup& setup, const sim::Scene& scene) {
  sim::Plant plant(scene, setup.model, setup.sensor.camera, setup.settings.noise,
                   setup.settings.slip, setup.settings.physics);
  hw::SerialPort port(options.plant_device, 460800);
  hw::CameraServer camera(
      options.pty_path + ".camera", [&] { return plant.Frame(); }, setup.sensor.depth_scale_m);
  const std::string truth_file =
      options.truth_file.empty() ? options.pty_path + ".truth.json" : options.truth_file;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::printf("emulator: scene %s, seed %u; the plant of the firmware on %s, camera on %s.camera\n",
              scene.name.c_str(), scene.seed, options.plant_device.c_str(),
              options.pty_path.c_str());
  std::fflush(stdout);
  // The plant keeps real time, as a robot's motors and encoders do: every control period it
  // applies the latest ACTUATE (a start or stop repeats in each until it is seen applied, so
  // none is lost with the ones skipped) and answers one SENSE. ACTUATEs that queued up while
  // nothing read the line (before this started) are not replayed as if time had passed.
  link::FrameDecoder decoder(link::PlantBodyLength);
  link::Frame frame;
  link::Actuate latest;
  bool have = false;
  uint8_t seq = 0;
  uint64_t cycles = 0;
  const auto start = std::chrono::steady_clock::now();
  hw::ServeInRealTime(
      &port, plant.control_period_s(),
      [&](const uint8_t* in, size_t n, double now_s, std::vector<uint8_t>* out) {
        for (size_t i = 0; i < n; ++i) {
          link::Actuate a;
          if (decoder.Push(in[i], &frame) &&
              frame.type == static_cast<uint8_t>(link::PlantType::kActuate) &&
              link::Decode(frame.body, frame.body_length, &a)) {
            latest = a;
            have = true;
          }
        }
        if (!have) return;
        const link::Sense sense = plant.Step(latest, now_s);
        latest.move_op = link::MoveOp::kNone;  // applied; the firmware repeats it if unseen
        uint8_t body[link::kMaxBody], bytes[link::kMaxEncoded];
        const size_t length =
            link::EncodeFrame(static_cast<uint8_t>(link::PlantType::kSense), seq++, body,
                              link::Encode(sense, body), bytes, sizeof bytes);
        out->insert(out->end(), bytes, bytes + length);
        ++cycles;
      },
      g_stop);
  io::WriteJson(truth_file, TruthJson(plant.Truth()));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "emulator: stopped after %llu plant cycles in %.1f s (%.1f Hz), %u frames dropped; "
      "wrote %s\n",
      static_cast<unsigned long long>(cycles), seconds, cycles / std::max(seconds, 1e-9),
      decoder.counters().dropped(), truth_file.c_str());
  return 0;
}

int RunEmulator(const EmulatorOptions& options) {
  if (options.scene_file.empty() || options.pty_path.empty()) {
    throw InputError("emulator needs --scene FILE and --pty PATH");
  }
  const RunSetup setup = LoadRunSetup(options.scene_file, options.robot_file);
  sim::Scene scene = setup.settings.scene;
  if (options.seed >= 0) scene.seed = static_cast<unsigned>(options.seed);
  if (!options.plant_device.empty()) return RunPlant(options, setup, scene);
  sim::Emulator emulator(scene, setup.model, setup.sensor.camera, setup.settings.noise,
                         setup.settings.slip, setup.settings.physics, options.faults);
  std::error_code error;
  if (fs::exists(fs::symlink_status(options.pty_path)) && !fs::is_symlink(options.pty_path)) {
    throw InputError(options.pty_path + ": exists and is not a symbolic link; not replacing it");
  }
  const hw::PtyPair pty = hw::OpenPty();
  fs::remove(options.pty_path, error);
  fs::create_symlink(pty.slave_path, options.pty_path, error);
  if (error) throw InputError(options.pty_path + ": cannot link the pseudo-terminal there");
  const std::string truth_file =
      options.truth_file.empty() ? options.pty_path + ".truth.json" : options.truth_file;
  {
    hw::SerialPort master(pty.master_fd);
    // A camera that cannot start takes the link it made with it: nothing is left dangling.
    std::unique_ptr<hw::CameraServer> camera_server;
    try {
      camera_server = std::make_unique<hw::CameraServer>(
          options.pty_path + ".camera", [&] { return emulator.Frame(); },
          setup.sensor.depth_scale_m);
    } catch (const InputError&) {
      close(pty.slave_fd);
      fs::remove(options.pty_path, error);
      throw;
    }
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::printf("emulator: scene %s, seed %u; controller on %s (%s), camera on %s.camera\n",
                scene.name.c_str(), scene.seed, options.pty_path.c_str(), pty.slave_path.c_str(),
                options.pty_path.c_str());
    std::fflush(stdout);
    hw::ServeInRealTime(
        &master, emulator.control_period_s(),
        [&](const uint8_t* in, size_t n, double now, std::vector<uint8_t>* out) {
          emulator.Step(in, n, now, out);
        },
        g_stop);
  }
  close(pty.slave_fd);
  fs::remove(options.pty_path, error);
  io::WriteJson(truth_file, TruthJson(emulator.Truth()));
  std::printf("emulator: stopped; wrote %s\n", truth_file.c_str());
  return 0;
}

int RunMissionOverLink(const MissionOptions& options) {
  if (!options.scene_file.empty()) {
    throw InputError("mission --link: the host knows no scene; give --link PATH without --scene");
  }
  if (options.out_dir.empty()) throw InputError("mission --link needs --out DIR");
  const kinematics::RobotModel model =
      io::LoadRobotModel(options.robot_file.empty() ? kDefaultRobotFile : options.robot_file);
  const sensor::DepthSensorConfig sensor = io::LoadDepthSensorConfig(
      options.camera_file.empty() ? kDefaultSensorFile : options.camera_file);
  // Before the robot moves: its report must have somewhere to go.
  io::MakeWritableDirectory(options.out_dir);
  // The device first (its errors name it), then the camera beside it.
  auto port = std::make_unique<hw::SerialPort>(options.link, options.baud);
  hw::DepthCamera camera = hw::SocketCamera(options.link + ".camera");
  hw::LinkRobot robot(std::move(port), std::move(camera), model);
  mission::MissionConfig config = Printing({});
  if (options.left_first) config.right_first = false;
  if (options.no_pose_correction) config.correct_poses = false;
  std::printf("mission: over the link %s at %d baud\n", options.link.c_str(), options.baud);
  mission::MissionReport report;
  if (robot.Connect()) {
    report = mission::RunMission(&robot, model, sensor.camera, sensor.depth_scale_m, config);
  } else {
    report.state = mission::MissionState::kLinkLost;
    report.message = robot.message();
  }
  if (report.state == mission::MissionState::kLinkLost && !robot.message().empty() &&
      report.message.find(robot.message()) == std::string::npos) {
    report.message += " (" + robot.message() + ")";
  }
  const fs::path out(options.out_dir);
  nlohmann::json json = io::MissionReportToJson(report);
  json["link"] = CountersJson(robot.counters());
  io::WriteJson((out / "report.json").string(), json);
  for (const auto& view : report.views) {
    io::WriteGray16Png((out / ("view_" + view.name + "_depth.png")).string(), view.depth.width,
                       view.depth.height, view.depth.data);
  }
  std::printf("end: %s (%s); computation %.1f ms\n", mission::to_string(report.state).c_str(),
              report.message.c_str(), report.compute_ms);
  const hw::LinkCounters c = robot.counters();
  std::printf(
      "link: %u setpoints sent, %u telemetry received, %u retries, %u + %u frames dropped\n",
      c.setpoints_sent, c.telemetry_received, c.commands_retried, c.frames_dropped,
      c.controller_frames_dropped);
  std::printf("wrote %s/report.json\n", options.out_dir.c_str());
  return report.state == mission::MissionState::kCarried ? 0 : 1;
}

}  // namespace planegrip::app
