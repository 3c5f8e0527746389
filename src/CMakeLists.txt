planegrip_add_library(core
  SOURCES core/polygon.cpp core/plane_fit.cpp core/eigen_batch.cpp
  DEPENDS Eigen3::Eigen)

planegrip_add_library(sensor
  SOURCES sensor/camera_model.cpp sensor/organized_cloud.cpp
  DEPENDS planegrip::core)

planegrip_add_library(perception
  SOURCES perception/plane_detector.cpp perception/detector/cells.cpp
          perception/detector/regions.cpp perception/detector/pixels.cpp
          perception/detector/finish.cpp perception/segmentation_score.cpp
          perception/detector_presets.cpp perception/object_estimator.cpp
  DEPENDS planegrip::core planegrip::sensor)

planegrip_add_library(mapping
  SOURCES mapping/plane_map.cpp mapping/plane_registration.cpp
  DEPENDS planegrip::core planegrip::perception)

planegrip_add_library(kinematics
  SOURCES kinematics/robot_model.cpp kinematics/leg_ik.cpp
  DEPENDS planegrip::core)

planegrip_add_library(planning
  SOURCES planning/observation_planner.cpp planning/grip_planner.cpp planning/grip_motion.cpp
  DEPENDS planegrip::core planegrip::kinematics)

# The Robot interface the mission drives and the simulator and the robot's driver implement:
# headers only, so that neither links the detector, the map or the planners.
add_library(planegrip_robot INTERFACE)
add_library(planegrip::robot ALIAS planegrip_robot)
target_include_directories(planegrip_robot INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(planegrip_robot INTERFACE planegrip::core planegrip::sensor
                      planegrip::kinematics)

planegrip_add_library(mission
  SOURCES mission/mission.cpp mission/grip_controller.cpp mission/trials.cpp
  DEPENDS planegrip::core planegrip::sensor planegrip::perception planegrip::mapping
          planegrip::kinematics planegrip::planning planegrip::robot)

planegrip_add_library(sim
  SOURCES sim/scene.cpp sim/depth_sensor.cpp sim/tracked_base.cpp sim/sim_robot.cpp sim/grip_physics.cpp
          sim/emulator.cpp
  DEPENDS planegrip::core planegrip::sensor planegrip::kinematics planegrip::robot
          planegrip::controller mujoco::mujoco)

# File formats, below the simulator: reading a depth PNG, a PCD or a SegComp image, a detector
# or sensor YAML, a URDF, and writing planes and plans links neither MuJoCo nor Cairo.
planegrip_add_library(io
  SOURCES io/file_bytes.cpp io/png_io.cpp io/pcd_reader.cpp io/segcomp_reader.cpp
          io/yaml_config.cpp io/plane_writers.cpp io/plan_writers.cpp io/robot_loader.cpp
  DEPENDS planegrip::core planegrip::sensor planegrip::perception planegrip::planning
          planegrip::kinematics urdfdom::urdfdom_model yaml-cpp nlohmann_json::nlohmann_json
          PNG::PNG)

# The simulator's and the mission's files: scenes, mission reports, runs.csv, the figures
# (Cairo). Headers in planegrip/io/ too.
planegrip_add_library(simio
  SOURCES io/scene_loader.cpp io/mission_writers.cpp io/trial_io.cpp io/figures.cpp
  DEPENDS planegrip::io planegrip::sim planegrip::mission yaml-cpp nlohmann_json::nlohmann_json
          PkgConfig::Cairo)

# Series of missions: series.json, the pool of runs with runs.csv in run order, the shards'
# merge, the series' outputs (the trials command is a front end to it).
planegrip_add_library(trials
  SOURCES trials/series.cpp
  DEPENDS planegrip::core planegrip::mission planegrip::simio nlohmann_json::nlohmann_json)

# The detector's per-pixel loops sum floats; letting the compiler reorder those sums is what
# lets it vectorise them. NaN tests stay valid (no -ffinite-math-only).
set_source_files_properties(perception/plane_detector.cpp perception/detector/cells.cpp
  perception/detector/regions.cpp perception/detector/pixels.cpp perception/detector/finish.cpp
  sensor/organized_cloud.cpp
  PROPERTIES COMPILE_OPTIONS "-fassociative-math;-fno-signed-zeros;-fno-trapping-math;-fno-math-errno")

# The link and the motor controller's side of it are portable (the firmware builds them too):
# no exceptions, no RTTI, no library but the C++ standard's headers.
planegrip_add_library(link
  SOURCES link/frame.cpp link/messages.cpp)
planegrip_add_library(controller
  SOURCES controller/controller.cpp
  DEPENDS planegrip::link)
foreach(portable planegrip_link planegrip_controller)
  target_compile_options(${portable} PRIVATE -fno-exceptions -fno-rtti)
endforeach()

# The console's HTTP server: POSIX sockets and epoll, nothing else.
planegrip_add_library(net
  SOURCES net/http.cpp net/http_server.cpp)
find_package(Threads REQUIRED)
target_link_libraries(planegrip_net PUBLIC Threads::Threads)

planegrip_add_library(hw
  SOURCES hw/serial.cpp hw/link_robot.cpp hw/serve.cpp
  DEPENDS planegrip::core planegrip::sensor planegrip::kinematics planegrip::robot planegrip::link)
find_package(Threads REQUIRED)
target_link_libraries(planegrip_hw PUBLIC Threads::Threads)
