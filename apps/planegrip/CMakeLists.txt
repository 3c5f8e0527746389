add_executable(planegrip main.cpp commands.cpp)
target_link_libraries(planegrip PRIVATE planegrip::io planegrip::perception CLI11::CLI11)
planegrip_configure_target(planegrip)
