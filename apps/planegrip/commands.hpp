#pragma once

#include <string>
#include <vector>

namespace planegrip::app {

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
  std::string robot_file = PLANEGRIP_CONFIG_DIR "/robot/planegrip_quadruped.urdf";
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
  std::string robot_file = PLANEGRIP_CONFIG_DIR "/robot/planegrip_quadruped.urdf";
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
};

struct TrialsOptions {
  std::string scene_file;
  int runs = 0;
  long long seed = 1;
  std::string out_dir;
  std::string shard = "0/1";  ///< "i/n": the runs with index % n == i
  std::string robot_file;     ///< empty: the scene's robot.description, else the default URDF
};

struct TrialsMergeOptions {
  std::vector<std::string> dirs;
  std::string out_dir;
};

struct ConfigDumpOptions {
  std::string preset = "paper";
};

/// Each returns the process exit code; bad input throws InputError (main reports it).
int RunDetect(const DetectOptions& options);
int RunEvalSegComp(const EvalSegCompOptions& options);
int RunConfigDump(const ConfigDumpOptions& options);
int RunPlanViews(const PlanViewsOptions& options);
int RunPlanGrip(const PlanGripOptions& options);
int RunMissionCommand(const MissionOptions& options);
int RunTrials(const TrialsOptions& options);
int RunTrialsMerge(const TrialsMergeOptions& options);

}  // namespace planegrip::app
