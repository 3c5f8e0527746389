# planegrip_add_benchmark(name DEPENDS ...): a Google Benchmark executable in build/bench/.
function(planegrip_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_DEPENDS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # test scenes
  target_compile_definitions(${name} PRIVATE
    PLANEGRIP_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  planegrip_configure_target(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

planegrip_add_benchmark(plane_detection_bench
  DEPENDS planegrip::simio planegrip::perception planegrip::sim)
planegrip_add_benchmark(planning_bench DEPENDS planegrip::simio planegrip::planning planegrip::sim)
planegrip_add_benchmark(mission_bench DEPENDS planegrip::simio planegrip::mission planegrip::sim)

# The console under 20 event watchers, and its E-STOP under a crowd of connections (plain
# programs: whole missions through the server).
foreach(bench console_load_bench console_estop_bench)
  add_executable(${bench} ${bench}.cpp)
  target_include_directories(${bench} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${bench} PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(${bench} PRIVATE PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PLANEGRIP_BINARY="$<TARGET_FILE:planegrip>")
  add_dependencies(${bench} planegrip)
  planegrip_configure_target(${bench})
  set_target_properties(${bench} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()

if(PLANEGRIP_WITH_PCL)
  find_package(PCL 1.10 REQUIRED COMPONENTS common features segmentation)
  target_link_libraries(plane_detection_bench PRIVATE ${PCL_LIBRARIES})
  target_include_directories(plane_detection_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(plane_detection_bench PRIVATE PLANEGRIP_WITH_PCL=1 ${PCL_DEFINITIONS})
endif()
