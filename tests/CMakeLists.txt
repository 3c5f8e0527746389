include(GoogleTest)

# Tests read the shared real data by relative path from the project root; each test that
# needs it skips with a message when it is absent (PLANEGRIP_DATA_DIR overrides).
set(PLANEGRIP_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

# SERIAL: the test runs alone (a real-time one, which a loaded machine would make late).
function(planegrip_add_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;DEPENDS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPENDS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    PLANEGRIP_TEST_DATA_DIR="${PLANEGRIP_TEST_DATA_DIR}"
    PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PLANEGRIP_BINARY="$<TARGET_FILE:planegrip>")
  planegrip_configure_target(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(ARG_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

planegrip_add_test(core_test
  SOURCES core/plane_fit_test.cpp core/polygon_test.cpp core/eigen_batch_test.cpp
  DEPENDS planegrip::core)
planegrip_add_test(sensor_test
  SOURCES sensor/camera_model_test.cpp sensor/organized_cloud_test.cpp
  DEPENDS planegrip::sensor)
planegrip_add_test(perception_test
  SOURCES perception/plane_detector_test.cpp perception/detector_stages_test.cpp
          perception/merge_tolerance_test.cpp
          perception/segmentation_score_test.cpp
          perception/real_data_test.cpp perception/object_estimator_test.cpp
  DEPENDS planegrip::perception planegrip::simio planegrip::sim)
# The stages' test reads the detector's private header (src/perception/detector/stages.hpp).
target_include_directories(perception_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
planegrip_add_test(io_test
  SOURCES io/png_io_test.cpp io/pcd_reader_test.cpp io/segcomp_reader_test.cpp
          io/yaml_config_test.cpp io/plane_writers_test.cpp io/bad_input_test.cpp
          io/scene_loader_test.cpp io/robot_loader_test.cpp io/figures_test.cpp
  DEPENDS planegrip::simio PkgConfig::Cairo)
planegrip_add_test(planning_test
  SOURCES planning/observation_planner_test.cpp planning/grip_planner_test.cpp planning/pregrip_view_test.cpp planning/further_view_test.cpp
          planning/friction_grip_test.cpp
  DEPENDS planegrip::planning planegrip::sim planegrip::simio)
find_package(orocos_kdl REQUIRED)
planegrip_add_test(kinematics_test
  SOURCES kinematics/leg_ik_test.cpp kinematics/kdl_crosscheck_test.cpp
  DEPENDS planegrip::kinematics planegrip::io ${orocos_kdl_LIBRARIES})
target_include_directories(kinematics_test SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
planegrip_add_test(mapping_test
  SOURCES mapping/plane_map_test.cpp mapping/plane_registration_test.cpp
  DEPENDS planegrip::mapping)
planegrip_add_test(mission_test
  SOURCES mission/mission_test.cpp mission/trials_test.cpp mission/grip_controller_test.cpp
  DEPENDS planegrip::mission planegrip::sim planegrip::simio)
planegrip_add_test(trials_test
  SOURCES trials/series_test.cpp
  DEPENDS planegrip::trials)
planegrip_add_test(sim_test
  SOURCES sim/scene_test.cpp sim/depth_sensor_test.cpp sim/tracked_base_test.cpp
          sim/grip_physics_test.cpp sim/emulator_test.cpp sim/plant_test.cpp
  DEPENDS planegrip::sim planegrip::simio)
planegrip_add_test(app_test
  SOURCES apps/planegrip_cli_test.cpp
  DEPENDS planegrip::simio planegrip::sim planegrip::mission)
add_dependencies(app_test planegrip)
planegrip_add_test(link_cli_test SERIAL
  SOURCES apps/link_cli_test.cpp
  DEPENDS planegrip::core)
add_dependencies(link_cli_test planegrip)
target_link_libraries(link_cli_test PRIVATE nlohmann_json::nlohmann_json)
planegrip_add_test(link_test
  SOURCES link/frame_test.cpp
  DEPENDS planegrip::link)
planegrip_add_test(controller_test
  SOURCES controller/controller_test.cpp
  DEPENDS planegrip::controller)
# The same tests with the controller and the link built under UBSan (aborting on the first
# report): every field value a host can send, in arithmetic that is defined.
planegrip_add_test(controller_ubsan_test
  SOURCES controller/controller_test.cpp ${PROJECT_SOURCE_DIR}/src/controller/controller.cpp
          ${PROJECT_SOURCE_DIR}/src/link/frame.cpp ${PROJECT_SOURCE_DIR}/src/link/messages.cpp)
target_include_directories(controller_ubsan_test PRIVATE ${PROJECT_SOURCE_DIR}/include)
# (-Wno-mismatched-new-delete: the test counts allocations with its own operator new, which
# GCC 12 cannot match to its delete once UBSan instruments them.)
target_compile_options(controller_ubsan_test PRIVATE
  -fsanitize=undefined -fno-sanitize-recover=undefined -Wno-mismatched-new-delete)
target_link_options(controller_ubsan_test PRIVATE -fsanitize=undefined)
# The host's end of the link against a scripted controller on a socket pair.
planegrip_add_test(net_test
  SOURCES net/http_test.cpp net/http_server_test.cpp
  DEPENDS planegrip::net)

planegrip_add_test(hw_test
  SOURCES hw/link_robot_test.cpp hw/base_move_test.cpp hw/byte_port_test.cpp
  DEPENDS planegrip::hw planegrip::io)
# The hostile-input suite (tests/hostile/make_cases.sh): several hundred bad inputs across
# every command, run as a user would run them.
planegrip_add_test(hostile_test
  SOURCES hostile/hostile_test.cpp
  DEPENDS planegrip::core)
add_dependencies(hostile_test planegrip)
# planegrip serve's HTTP API, from a C++ client.
planegrip_add_test(console_test
  SOURCES apps/console_test.cpp
  DEPENDS planegrip::core)
add_dependencies(console_test planegrip)
target_link_libraries(console_test PRIVATE nlohmann_json::nlohmann_json)
# The console in a real browser (chromium and puppeteer-core; skipped, saying why, without them).
# Every C++ source as .clang-format writes it (clang-format from install-deps).
add_test(NAME Format.SourcesAreClangFormatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)

add_test(NAME BrowserConsole COMMAND ${PROJECT_SOURCE_DIR}/scripts/browser-test.sh ${CMAKE_BINARY_DIR})
# Alone (RUN_SERIAL): ten tabs' E-STOPs must each be answered within the page's 2 s, which a
# MuJoCo mission and twenty watchers beside it on two cores once delayed (tab 4 of 10).
set_tests_properties(BrowserConsole PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
# A second host of the serial link, written from docs/protocol.md alone in JavaScript, against
# the emulator in real time (about 6 s; skipped without node, which install-deps.sh installs).
add_test(NAME SpecHost
  COMMAND sh -c "command -v node >/dev/null || { echo 'SpecHost: SKIPPED: no node'; exit 77; }; exec node \"$1\" \"$2\" \"$3\" \"$4\""
          spec-host ${PROJECT_SOURCE_DIR}/tests/link/spec_host.mjs $<TARGET_FILE:planegrip>
          ${PROJECT_SOURCE_DIR}/config/scenes/paper_box.yaml ${CMAKE_BINARY_DIR}/spec-host)
set_tests_properties(SpecHost PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
