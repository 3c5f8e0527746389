# CivetWeb's CMake package in Debian 12 names a server binary the -dev package does not ship,
# so the library and header are found directly.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)

add_executable(planegrip main.cpp commands.cpp link_commands.cpp console.cpp)
target_include_directories(planegrip PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(planegrip PRIVATE planegrip::io planegrip::perception planegrip::planning
                      planegrip::sim planegrip::kinematics planegrip::mission planegrip::hw
                      CLI11::CLI11 ${CIVETWEB_LIBRARY})
planegrip_configure_target(planegrip)
# The shipped robot and sensor files, the default for --robot; the console's page.
target_compile_definitions(planegrip PRIVATE PLANEGRIP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           PLANEGRIP_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
