// planegrip: the command-line program. Parses arguments, calls the library, reports.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "planegrip/core/error.hpp"

namespace {

// A number in [lo, hi], and finite: CLI11's Range and PositiveNumber let NaN through (every
// comparison with it is false). With `above_lo`, lo itself is refused.
CLI::Validator FiniteIn(double lo, double hi, bool above_lo = false) {
  char description[96];
  std::snprintf(description, sizeof description, "FLOAT in %s%g, %g]", above_lo ? "(" : "[", lo,
                hi);
  return CLI::Validator(
      [lo, hi, above_lo](std::string& text) -> std::string {
        double value = 0.0;
        char bound[96];
        std::snprintf(bound, sizeof bound, "%s%g, %g]", above_lo ? "(" : "[", lo, hi);
        if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value) || value < lo ||
            value > hi || (above_lo && value == lo)) {
          return "'" + text + "' is not a finite number in " + bound;
        }
        return std::string();
      },
      description);
}

// CLI11 reports a mistyped command only as "a subcommand is required", and an option before
// any command ("planegrip --bogus") only as a missing command: each is named instead, exit 2
// (0: the command line may be parsed).
int RefuseUnknownCommand(CLI::App& app, int argc, char** argv) {
  const auto commands = app.get_subcommands([](CLI::App*) { return true; });
  const bool known = argc < 2 || argv[1][0] == '-' ||
                     std::any_of(commands.begin(), commands.end(),
                                 [&](CLI::App* c) { return c->get_name() == argv[1]; });
  const std::string first = argc >= 2 ? argv[1] : "";
  if (argc >= 2 && first[0] == '-' && first != "-h" && first != "--help" && first != "--version") {
    std::fprintf(stderr,
                 "planegrip: error: unknown option '%s' before the command (run "
                 "planegrip --help)\n",
                 argv[1]);
    return 2;
  }
  if (!known) {
    std::fprintf(stderr,
                 "planegrip: error: unknown command '%s' (detect, eval-segcomp, plan-views, "
                 "plan-grip, mission, trials, emulator, serve, config)\n",
                 argv[1]);
    return 2;
  }
  return 0;
}

}  // namespace

namespace planegrip::app {
namespace {

// The program's commands: each one's options and its CLI11 subcommand, added by one method
// each; Run calls the command that was parsed.
class Cli {
 public:
  explicit Cli(CLI::App& app) : app(app) {
    AddDetect();
    AddEvalSegComp();
    AddPlanViews();
    AddPlanGrip();
    AddMission();
    AddTrials();
    AddEmulator();
    AddTrialsMerge();
    AddConfigDump();
    AddServe();
  }

  // The parsed command's exit status (InputError and other exceptions are the caller's).
  int Run() const {
    if (detect_cmd->parsed()) return RunDetect(detect);
    if (eval_cmd->parsed()) return RunEvalSegComp(eval);
    if (dump_cmd->parsed()) return RunConfigDump(dump);
    if (views_cmd->parsed()) return RunPlanViews(views);
    if (grip_cmd->parsed()) return RunPlanGrip(grip);
    if (mission_cmd->parsed()) return RunMissionCommand(mission);
    if (merge_cmd->parsed()) return RunTrialsMerge(merge);
    if (trials_cmd->parsed()) return RunTrials(trials);
    if (emulator_cmd->parsed()) return RunEmulator(emulator);
    if (serve_cmd->parsed()) return RunServe(serve);
    return 1;
  }

 private:
  void AddDetect() {
    detect_cmd = app.add_subcommand("detect", "Detect the planes in one depth frame");
    detect_cmd->add_option("input", detect.input, "Depth input: .png (16-bit), .pcd or .range")
        ->required();
    auto* camera = detect_cmd->add_option("--camera", detect.camera_file, "Sensor YAML file");
    detect_cmd->add_option("--intrinsics", detect.intrinsics, "Pinhole fx,fy,cx,cy in pixels")
        ->excludes(camera);
    detect_cmd
        ->add_option("--depth-scale", detect.depth_scale_m,
                     "Metres per depth unit of a PNG (default 0.001 or the sensor file's)")
        ->check(FiniteIn(0.0, 1.0, true));
    detect_cmd->add_option("--preset", detect.preset,
                           "Detector preset: paper, kinect, segcomp-abw (default by input type)");
    detect_cmd->add_option("--detector", detect.detector_file, "Detector YAML over the preset");
    detect_cmd->add_option("--repeat", detect.repeat, "Time N runs, report the median")
        ->check(CLI::Range(1, 100000));
    detect_cmd->add_option("--out", detect.out_dir, "Output directory")->required();
  }

  void AddEvalSegComp() {
    eval_cmd = app.add_subcommand("eval-segcomp",
                                  "Score plane detection on SegComp ABW images (Hoover et al.)");
    eval_cmd->add_option("dir", eval.dir, "Directory of abw.test.N.range and .gt-seg files")
        ->required();
    eval_cmd->add_option("--tolerance", eval.tolerance, "Overlap tolerance T in (0.5, 1]")
        ->check(FiniteIn(0.5, 1.0, true));
    eval_cmd->add_option("--json", eval.json_file, "Also write the results as JSON");
    eval_cmd->add_option("--preset", eval.preset, "Detector preset");
    eval_cmd->add_option("--detector", eval.detector_file, "Detector YAML over the preset");
  }

  void AddPlanViews() {
    views_cmd = app.add_subcommand("plan-views",
                                   "Compute the observation positions P and Q (paper, Section 4)");
    views_cmd->add_option("--scene", views.scene_file, "Scene YAML file")->required();
    views_cmd->add_option("--robot", views.robot_file, "Robot URDF (the sensor's mounting)");
    views_cmd->add_option("--camera", views.camera_file,
                          "Sensor YAML for the field of view (default: the paper's 62 x 45 deg)");
    views_cmd->add_option("--json", views.json_file, "Also write the plan as JSON");
    views_cmd->add_option("--figure", views.figure_prefix,
                          "Write PREFIX.png and PREFIX.svg (Fig. 5)");
  }

  void AddPlanGrip() {
    grip_cmd = app.add_subcommand(
        "plan-grip", "Choose the faces to grip and where to stand (paper, Section 3.3)");
    auto* scene_opt = grip_cmd->add_option("--scene", grip.scene_file, "Scene YAML file");
    auto* faces_opt = grip_cmd->add_option(
        "--faces", grip.faces, "Faces of the scene's object: front,left,right,... or all");
    auto* from_opt = grip_cmd->add_option("--from", grip.from, "Robot pose x_m,y_m,yaw_deg");
    auto* planes_opt = grip_cmd->add_option("--planes", grip.planes_file,
                                            "planes.json from planegrip detect (camera frame)");
    auto* pose_opt = grip_cmd->add_option("--pose", grip.pose,
                                          "Robot pose x_m,y_m,yaw_deg the planes were seen from");
    grip_cmd->add_option("--robot", grip.robot_file, "Robot URDF");
    grip_cmd->add_option("--json", grip.json_file, "Also write the plan as JSON");
    grip_cmd->add_option("--figure", grip.figure_prefix,
                         "Write PREFIX.png and PREFIX.svg (Figs. 9 and 10)");
    scene_opt->needs(faces_opt, from_opt)->excludes(planes_opt)->excludes(pose_opt);
    planes_opt->needs(pose_opt);
  }

  void AddMission() {
    mission_cmd = app.add_subcommand(
        "mission", "Run the autonomous mission in simulation (observe, plan, move, fuse, grip)");
    auto* mission_scene = mission_cmd->add_option("--scene", mission.scene_file, "Scene YAML file");
    auto* mission_link = mission_cmd->add_option(
        "--link", mission.link,
        "Run over the serial link at this device (the robot, or planegrip emulator's --pty)");
    mission_scene->excludes(mission_link);
    mission_cmd->add_option("--baud", mission.baud, "The link's baud rate (default 460800)")
        ->needs(mission_link);
    mission_cmd
        ->add_option("--camera", mission.camera_file,
                     "Over the link: the depth sensor's YAML (default: the pico flex)")
        ->needs(mission_link);
    mission_cmd->add_option("--out", mission.out_dir, "Output directory")->required();
    mission_cmd->add_option("--seed", mission.seed, "Seed (default: the scene's)")
        ->check(CLI::Range(0LL, 4294967295LL));
    mission_cmd->add_option(
        "--robot", mission.robot_file,
        "Robot URDF (default: the scene's robot.description, else the shipped robot)");
    mission_cmd->add_flag("--left-first", mission.left_first, "Observe O, Q, P instead of O, P, Q");
    mission_cmd->add_flag("--no-pose-correction", mission.no_pose_correction,
                          "Fuse the views on odometry alone (no plane registration)");
    mission_cmd->add_flag("--no-pregrip-view", mission.no_pregrip_view,
                          "Drive to the grip pose blind (no look from the pre-grip pose)");
    mission_cmd
        ->add_option("--slip-scale", mission.slip_scale,
                     "Scale all four slip sigmas of the scene by K (default 1)")
        ->check(FiniteIn(0.0, 20.0))
        ->excludes(mission_link);
  }

  void AddTrials() {
    trials_cmd = app.add_subcommand(
        "trials", "Run N independent missions and summarise them (runs.csv, summary.json)");
    trials_cmd->add_option("--scene", trials.scene_file, "Scene YAML file");
    trials_cmd->add_option("--runs", trials.runs, "Number of runs")->check(CLI::Range(1, 1000000));
    trials_cmd->add_option("--seed", trials.seed, "Seed K the runs' seeds derive from")
        ->check(CLI::Range(0LL, 4294967295LL));
    auto* trials_out = trials_cmd->add_option("--out", trials.out_dir, "Output directory");
    trials_cmd
        ->add_option("--resume", trials.resume_dir,
                     "Complete the interrupted series in this directory (its series.json)")
        ->excludes(trials_out);
    trials_cmd->add_option("--shard", trials.shard, "i/n: run the i-th of n disjoint slices");
    trials_cmd->add_flag("--no-pose-correction", trials.no_pose_correction,
                         "The missions fuse the views on odometry alone (no plane registration)");
    trials_cmd->add_flag("--no-pregrip-view", trials.no_pregrip_view,
                         "The missions drive to the grip pose blind (no pre-grip view)");
    trials_cmd
        ->add_option("--slip-scale", trials.slip_scale,
                     "Scale all four slip sigmas of the scene by K (default 1)")
        ->check(FiniteIn(0.0, 20.0));
    trials_cmd
        ->add_option("--jobs", trials.jobs,
                     "Missions at once (default 0: one per core; over the link always 1)")
        ->check(CLI::Range(0, 256));
    trials_cmd->add_option("--robot", trials.robot_file,
                           "Robot URDF (default: the scene's, else the shipped robot)");
    auto* over_link = trials_cmd->add_flag(
        "--over-link", trials.over_link,
        "Run each mission through the serial protocol (emulator and host over a pty, real time)");
    trials_cmd
        ->add_option("--link-faults", trials.link_faults,
                     "Faults on the wire: corrupt=R,drop=R,latency_ms=T,cut_after_s=T")
        ->needs(over_link);
  }

  void AddEmulator() {
    emulator_cmd = app.add_subcommand(
        "emulator", "Emulate the robot's motor controller on a pseudo-terminal (simulated robot)");
    emulator_cmd->add_option("--scene", emulator.scene_file, "Scene YAML file")->required();
    emulator_cmd
        ->add_option("--pty", emulator.pty_path,
                     "Make a symbolic link to the pseudo-terminal here (the camera's "
                     "socket is PATH.camera)")
        ->required();
    emulator_cmd->add_option("--robot", emulator.robot_file, "Robot URDF");
    emulator_cmd->add_option("--plant", emulator.plant_device,
                             "Hardware in the loop: answer the firmware's drivers on this serial "
                             "device (the plant link); --pty then names the firmware's host link, "
                             "beside which the camera is served");
    emulator_cmd->add_option("--seed", emulator.seed, "Seed (default: the scene's)")
        ->check(CLI::Range(0LL, 4294967295LL));
    emulator_cmd->add_option("--truth", emulator.truth_file,
                             "Where to write what really happened (default PATH.truth.json)");
    emulator_cmd
        ->add_option("--corrupt-rate", emulator.faults.corrupt_rate,
                     "Probability that a frame has a byte changed")
        ->check(FiniteIn(0.0, 1.0));
    emulator_cmd
        ->add_option("--drop-rate", emulator.faults.drop_rate, "Probability that a frame is lost")
        ->check(FiniteIn(0.0, 1.0));
    emulator_cmd->add_option("--latency-ms", emulator.faults.latency_ms, "Delay every frame")
        ->check(FiniteIn(0.0, 10000.0));
    emulator_cmd
        ->add_option("--cut-after-s", emulator.faults.cut_after_s,
                     "Cut the link this long after the start")
        ->check(FiniteIn(0.0, 1e6));
    emulator_cmd
        ->add_option("--cut-in-carry-s", emulator.faults.cut_in_carry_s,
                     "Cut the link this long after the carry begins")
        ->check(FiniteIn(0.0, 1e6));
  }

  void AddTrialsMerge() {
    merge_cmd = trials_cmd->add_subcommand("merge", "Combine the shards' results");
    merge_cmd->add_option("dirs", merge.dirs, "Directories with runs.csv")->required();
    merge_cmd->add_option("--out", merge.out_dir, "Output directory")->required();
  }

  void AddConfigDump() {
    config_cmd = app.add_subcommand("config", "Print configuration");
    dump_cmd = config_cmd->add_subcommand("dump", "Print a detector preset as YAML");
    config_cmd->require_subcommand(1);
    dump_cmd->add_option("--preset", dump.preset, "Detector preset");
  }

  void AddServe() {
    serve_cmd = app.add_subcommand(
        "serve", "The operator's console: a web page to drive, start, watch and stop the robot");
    auto* serve_scene =
        serve_cmd->add_option("--scene", serve.scene_file, "Scene YAML file (the simulator)");
    auto* serve_link = serve_cmd->add_option("--link", serve.link,
                                             "The robot over this serial device (not a scene)");
    serve_scene->excludes(serve_link);
    serve_cmd->add_option("--baud", serve.baud, "The link's baud rate (default 460800)")
        ->needs(serve_link);
    serve_cmd->add_option("--camera", serve.camera_file, "Over the link: the depth sensor's YAML")
        ->needs(serve_link);
    serve_cmd->add_option("--robot", serve.robot_file, "Robot URDF (default: the scene's)");
    serve_cmd->add_option("--bind", serve.bind,
                          "HOST:PORT to listen on (default 127.0.0.1:8080; port 0: any free)");
    serve_cmd->add_option("--token-file", serve.token_file,
                          "Read the access token from this file (default: a random one)");
    serve_cmd->add_option("--web-root", serve.web_root, "The page's files (default: the shipped)");
    serve_cmd->add_option("--allow-host", serve.allow_hosts,
                          "A host name the page may be reached by, besides the bound address "
                          "(repeatable; any other Host header is refused)");
    serve_cmd->add_option("--out", serve.out_dir, "Each mission's outputs, in run-N/");
    serve_cmd
        ->add_option("--control-lapse", serve.control_lapse_s,
                     "Seconds without a request from the operator in control before the control "
                     "lock lapses (default 15)")
        ->check(FiniteIn(0.5, 3600.0));
    serve_cmd
        ->add_option("--drive-limit", serve.link_drive_limit_m,
                     "Over the link: metres the drive commands may move the robot in all between "
                     "two missions (default 3)")
        ->check(FiniteIn(0.0, 100.0))
        ->needs(serve_link);
    serve_cmd
        ->add_option("--pace", serve.pace,
                     "The simulated robot's speed against real time (default 1; 0: flat out)")
        ->check(FiniteIn(0.0, 100.0));
  }

  CLI::App& app;
  DetectOptions detect;
  EvalSegCompOptions eval;
  PlanViewsOptions views;
  PlanGripOptions grip;
  MissionOptions mission;
  TrialsOptions trials;
  EmulatorOptions emulator;
  TrialsMergeOptions merge;
  ConfigDumpOptions dump;
  ServeOptions serve;
  CLI::App *detect_cmd = nullptr, *eval_cmd = nullptr, *views_cmd = nullptr, *grip_cmd = nullptr,
           *mission_cmd = nullptr, *trials_cmd = nullptr, *emulator_cmd = nullptr,
           *merge_cmd = nullptr, *config_cmd = nullptr, *dump_cmd = nullptr, *serve_cmd = nullptr;
};

}  // namespace
}  // namespace planegrip::app

int main(int argc, char** argv) {
  CLI::App app{"planegrip: find, grip and carry box-like objects from depth images"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "planegrip 0.1.0");
  const planegrip::app::Cli cli(app);
  if (const int refused = RefuseUnknownCommand(app, argc, argv)) return refused;
  // Help and version exit 0; every other parse error is bad input: its message, and 2.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return cli.Run();
  } catch (const planegrip::InputError& e) {
    std::fprintf(stderr, "planegrip: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planegrip: internal error: %s\n", e.what());
    return 3;
  }
}
