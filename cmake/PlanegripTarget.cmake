# One place that sets the language standard, warnings and sanitizers for every planegrip target.
function(planegrip_configure_target target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(CMAKE_BUILD_TYPE STREQUAL "Release")
    # The detector's inner loops are written for the vectorizer; -march is left to the user
    # (a robot's PC and the build machine are often not the same CPU).
    target_compile_options(${target} PRIVATE -O3)
  endif()
  if(PLANEGRIP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# planegrip_add_library(name SOURCES ... DEPENDS ...): one library per module.
function(planegrip_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  add_library(planegrip_${name} ${ARG_SOURCES})
  add_library(planegrip::${name} ALIAS planegrip_${name})
  target_include_directories(planegrip_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(planegrip_${name} PUBLIC ${ARG_DEPENDS})
  planegrip_configure_target(planegrip_${name})
  if(PLANEGRIP_SANITIZE)
    target_link_options(planegrip_${name} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()
