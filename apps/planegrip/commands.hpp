#pragma once

#include <string>
#include <vector>

#include "planegrip/hw/link_robot.hpp"
#include "planegrip/io/mission_writers.hpp"
#include "planegrip/io/scene_loader.hpp"
#include "planegrip/io/yaml_config.hpp"
#include "planegrip/kinematics/robot_model.hpp"
#include "planegrip/mission/mission.hpp"
#include "planegrip/sim/emulator.hpp"
#include "planegrip/sim/sim_robot.hpp"

namespace planegrip::app {

/// The shipped robot and depth sensor: the defaults wherever a command takes --robot or
/// --camera.
constexpr const char* kDefaultRobotFile = PLANEGRIP_CONFIG_DIR "/robot/planegrip_quadruped.urdf";
constexpr const char* kDefaultSensorFile = PLANEGRIP_CONFIG_DIR "/sensors/pico_flex.yaml";

/// A scene with its run settings; the command line's robot overrides the scene's, and the
/// scene's the default.
struct RunSetup {
  io::SceneSettings settings;
  kinematics::RobotModel model;
  sensor::DepthSensorConfig sensor;
};
RunSetup LoadRunSetup(const std::string& scene_file, const std::string& robot_file);

/// Everything a simulated mission writes into `out_dir` (report.json, the views, figures,
/// fused planes, physics trace); returns the simulator's truth beside it.
io::MissionTruth WriteSimMissionOutputs(const std::string& out_dir,
                                        const mission::MissionReport& report,
                                        const sim::Scene& scene, const sim::SimRobot& robot,
                                        const kinematics::RobotModel& model,
                                        const sensor::DepthSensorConfig& sensor,
                                        const mission::MissionConfig& config);

/// A pose in W as JSON: {"x_m", "y_m", "yaw_deg"} (the emulator's truth, the console's events).
nlohmann::json PoseJson(const Pose2& p);

/// "corrupt=R,drop=R,latency_ms=T,cut_after_s=T" (any subset); InputError naming the part.
sim::LinkFaults ParseLinkFaults(const std::string& text);

struct DetectOptions {
  std::string input;           ///< .png, .pcd or .range
  std::string camera_file;     ///< sensor YAML (PNG input)
  std::string intrinsics;      ///< "fx,fy,cx,cy" (PNG input)
  double depth_scale_m = 0.0;  ///< 0: from the sensor file, else 0.001
  std::string preset;          ///< empty: chosen from the input type
  std::string detector_file;   ///< detector YAML over the preset
  int repeat = 1;
  std::string out_dir;
};

struct EvalSegCompOptions {
  std::string dir;
  double tolerance = 0.8;
  std::string json_file;
  std::string preset = "segcomp-abw";
  std::string detector_file;
};

struct PlanViewsOptions {
  std::string scene_file;
  std::string robot_file = kDefaultRobotFile;
  std::string json_file;
  std::string camera_file;    ///< sensor YAML for the field of view (default: the paper's)
  std::string figure_prefix;  ///< writes PREFIX.png and PREFIX.svg (Fig. 5)
};

struct PlanGripOptions {
  std::string scene_file;   ///< with `faces`: the true faces of the scene's object
  std::string faces;        ///< "front,left,right" or "all"
  std::string from;         ///< "x_m,y_m,yaw_deg": where the robot is
  std::string planes_file;  ///< or: detected planes (camera frame) ...
  std::string pose;         ///< ... seen from this robot pose, "x_m,y_m,yaw_deg"
  std::string robot_file = kDefaultRobotFile;
  std::string json_file;
  std::string figure_prefix;  ///< writes PREFIX.png and PREFIX.svg (Figs. 9 and 10)
};

struct MissionOptions {
  std::string scene_file;
  std::string out_dir;
  long long seed = -1;              ///< -1: the scene's
  std::string robot_file;           ///< empty: the scene's robot.description, else the default URDF
  bool left_first = false;          ///< O-Q-P instead of O-P-Q
  bool no_pose_correction = false;  ///< fuse views on odometry alone
  bool no_pregrip_view = false;     ///< drive to R blind (no look from the pre-grip pose)
  double slip_scale = 1.0;          ///< every slip sigma of the scene times this
  std::string link;                 ///< a serial device: the mission over the link, no scene
  int baud = 460800;
  std::string camera_file;  ///< over the link: the sensor YAML (default: pico flex)
};

struct EmulatorOptions {
  std::string scene_file;
  std::string pty_path;  ///< a symbolic link to the pseudo-terminal is made here
  std::string robot_file;
  std::string truth_file;  ///< default: PATH.truth.json
  long long seed = -1;
  sim::LinkFaults faults;
  /// Hardware in the loop: no controller here; the firmware's drivers are answered over this
  /// serial device (the plant link, docs/firmware.md), and the camera is served at --pty
  /// PATH.camera (PATH: the firmware's host UART, which the caller links there).
  std::string plant_device;
};

struct TrialsOptions {
  std::string scene_file;
  int runs = 0;
  long long seed = 1;
  std::string out_dir;
  std::string shard = "0/1";        ///< "i/n": the runs with index % n == i
  std::string robot_file;           ///< empty: the scene's robot.description, else the default URDF
  bool over_link = false;           ///< each mission through the protocol, over a pty pair
  std::string link_faults;          ///< "corrupt=R,drop=R,latency_ms=T"
  std::string resume_dir;           ///< complete the interrupted series in this directory
  double slip_scale = 1.0;          ///< every slip sigma of the scene times this
  bool no_pose_correction = false;  ///< the missions fuse views on odometry alone
  bool no_pregrip_view = false;     ///< the missions drive to R blind
  int jobs = 0;                     ///< missions at once; 0: one per core (over the link: 1)
};

struct TrialsMergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;
};

struct ServeOptions {
  std::string scene_file;
  std::string robot_file;
  std::string bind = "127.0.0.1:8080";
  std::string token_file;                    ///< empty: a random token, printed with the URL
  std::string web_root = PLANEGRIP_WEB_DIR;  ///< the page's files
  std::string out_dir = "out/serve";         ///< each mission's outputs, in run-N/
  double pace = 1.0;  ///< the simulated robot's speed against real time (0: as fast as it runs)
  std::string link;   ///< the real robot over this serial device, not the simulator
  int baud = 460800;
  std::string camera_file;  ///< over the link: the depth sensor's YAML
  /// Host names (besides the bound address) a request's Host header may give: the names the
  /// operator reaches the robot's PC by. Any other Host is refused (DNS rebinding).
  std::vector<std::string> allow_hosts;
  /// The control lock lapses when its holder sends nothing for this long (its page polls
  /// several times a second), so a closed laptop does not keep everyone else from driving.
  double control_lapse_s = 15.0;
  /// Over the link: how far the drive commands may move the robot in all between two
  /// missions (the sum of their distances; turns are free).
  double link_drive_limit_m = 3.0;
};

struct ConfigDumpOptions {
  std::string preset = "paper";
};

/// Each returns the process exit code; bad input throws InputError (main reports it).
int RunDetect(const DetectOptions& options);
int RunEvalSegComp(const EvalSegCompOptions& options);
int RunConfigDump(const ConfigDumpOptions& options);
int RunServe(const ServeOptions& options);
int RunPlanViews(const PlanViewsOptions& options);
int RunPlanGrip(const PlanGripOptions& options);
int RunMissionCommand(const MissionOptions& options);
int RunTrials(const TrialsOptions& options);
int RunTrialsMerge(const TrialsMergeOptions& options);
int RunEmulator(const EmulatorOptions& options);
int RunMissionOverLink(const MissionOptions& options);

/// One mission through the protocol: the controller emulator and the host's LinkRobot in
/// one process, over a pseudo-terminal pair, in real time.
struct OverLinkRun {
  mission::MissionReport report;
  sim::EmulatorTruth truth;
  hw::LinkCounters counters;
};
OverLinkRun RunMissionOverPty(const RunSetup& setup, const sim::Scene& scene,
                              const mission::MissionConfig& config, const sim::LinkFaults& faults);

}  // namespace planegrip::app
