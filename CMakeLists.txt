cmake_minimum_required(VERSION 3.16)
# C is enabled as well as CXX because PCL's VTK dependency needs it (see DEVELOPERS.md).
project(planegrip VERSION 0.1.0 LANGUAGES C CXX)

option(PLANEGRIP_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(PLANEGRIP_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(PLANEGRIP_WITH_PCL "Also time PCL's OrganizedMultiPlaneSegmentation in the benchmark" OFF)
option(PLANEGRIP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PLANEGRIP_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies the sanitizers)" OFF)
if(PLANEGRIP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PLANEGRIP_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++): libFuzzer")
  endif()
  set(PLANEGRIP_SANITIZE ON)
  # Every planegrip library is instrumented for the fuzzer's coverage.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/PlanegripTarget.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco 2.2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(Cairo REQUIRED IMPORTED_TARGET cairo)

add_subdirectory(src)
add_subdirectory(apps/planegrip)

if(PLANEGRIP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(PLANEGRIP_FUZZ)
  add_subdirectory(fuzz)
endif()

if(PLANEGRIP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
