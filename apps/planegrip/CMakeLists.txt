add_executable(planegrip main.cpp commands.cpp link_commands.cpp console.cpp)
target_link_libraries(planegrip PRIVATE planegrip::simio planegrip::perception planegrip::planning
                      planegrip::sim planegrip::kinematics planegrip::mission planegrip::trials planegrip::hw
                      planegrip::net CLI11::CLI11)
planegrip_configure_target(planegrip)
# The shipped robot and sensor files, the default for --robot; the console's page.
target_compile_definitions(planegrip PRIVATE PLANEGRIP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                           PLANEGRIP_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
