add_executable(plane_detection_bench plane_detection_bench.cpp)
target_link_libraries(plane_detection_bench PRIVATE planegrip::io planegrip::perception
                      planegrip::sim benchmark::benchmark)
target_include_directories(plane_detection_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(plane_detection_bench PRIVATE
  PLANEGRIP_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
planegrip_configure_target(plane_detection_bench)

if(PLANEGRIP_WITH_PCL)
  find_package(PCL 1.10 REQUIRED COMPONENTS common features segmentation)
  target_link_libraries(plane_detection_bench PRIVATE ${PCL_LIBRARIES})
  target_include_directories(plane_detection_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(plane_detection_bench PRIVATE PLANEGRIP_WITH_PCL=1 ${PCL_DEFINITIONS})
endif()
set_target_properties(plane_detection_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE planegrip::io planegrip::planning planegrip::sim
                      benchmark::benchmark)
target_compile_definitions(planning_bench PRIVATE PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
planegrip_configure_target(planning_bench)
set_target_properties(planning_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

add_executable(mission_bench mission_bench.cpp)
target_link_libraries(mission_bench PRIVATE planegrip::io planegrip::mission planegrip::sim
                      benchmark::benchmark)
target_compile_definitions(mission_bench PRIVATE PLANEGRIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
planegrip_configure_target(mission_bench)
set_target_properties(mission_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
