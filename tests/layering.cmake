# The layering, checked file by file: `cmake -DSOURCE_DIR=<repo> -P tests/layering.cmake`.
#
# Every #include "<path>" of a project file must name a header of its own module or of a
# module it may depend on. The include path already refuses a folder a target does not link
# (CMakeLists.txt, shake_library); this check also separates config's types (config_model,
# which the servo thread's code links) from config's YAML loader, and gives one message per
# offending line.

# module: the paths (prefixes) it owns
set(owns_config_model
    "config/rig_config.hpp;config/safety_config.hpp;config/stroke_check.hpp;config/hydraulic_constants.hpp")
set(owns_config "config/")
set(owns_servo "control/servo/;control/safety/")
set(owns_control "control/")
set(owns_plant_sim "plant_sim/")
set(owns_hal "hal/")
set(owns_rt "daemon/rt/")
set(owns_station "daemon/station/")
set(owns_protocol "daemon/protocol/")
set(owns_socket "daemon/lib/")
set(owns_jobs "daemon/jobs/")
set(owns_core "daemon/core/;daemon/options.;daemon/shaketabled_main.cpp")
set(owns_shakectl "daemon/shakectl/")
# most specific first: a path belongs to the first module whose prefix it starts with
set(modules config_model config servo control plant_sim hal rt station protocol socket jobs
    core shakectl)

# module: the modules it may include (itself always)
set(may_config_model "")
set(may_config "config_model")
set(may_servo "config_model")
set(may_control "config_model;config;servo")
set(may_plant_sim "config_model")
set(may_hal "config_model;plant_sim")
set(may_rt "config_model")
set(may_station "config_model;rt;hal;plant_sim;servo")
set(may_protocol "config_model;config")
set(may_socket "config_model;config;protocol;rt")
set(may_jobs "config_model;config;servo;control;plant_sim;hal;rt;station")
set(may_core "config_model;config;servo;control;plant_sim;hal;rt;station;protocol;socket;jobs")
set(may_shakectl "config_model;config;servo;control;protocol")

function(module_of path out)
  foreach(m IN LISTS modules)
    foreach(prefix IN LISTS owns_${m})
      string(FIND "${path}" "${prefix}" at)
      if(at EQUAL 0)
        set(${out} ${m} PARENT_SCOPE)
        return()
      endif()
    endforeach()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/config/*.[ch]pp ${SOURCE_DIR}/control/*.[ch]pp ${SOURCE_DIR}/plant_sim/*.[ch]pp
     ${SOURCE_DIR}/hal/*.[ch]pp ${SOURCE_DIR}/daemon/*.[ch]pp)
set(violations 0)
foreach(file IN LISTS files)
  module_of(${file} from)
  if(from STREQUAL "")
    message(SEND_ERROR "${file}: belongs to no module of tests/layering.cmake")
    math(EXPR violations "${violations} + 1")
    continue()
  endif()
  file(STRINGS ${SOURCE_DIR}/${file} lines REGEX "^#include \"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
    module_of(${header} to)
    if(to STREQUAL "" OR to STREQUAL from)
      continue()
    endif()
    list(FIND may_${from} ${to} allowed)
    if(allowed EQUAL -1)
      message(SEND_ERROR "${file}: includes ${header} (${to}), which ${from} may not depend on")
      math(EXPR violations "${violations} + 1")
    endif()
  endforeach()
endforeach()
list(LENGTH files count)
if(violations GREATER 0)
  message(FATAL_ERROR "${violations} include(s) against the layering, in ${count} files")
endif()
message(STATUS "layering: ${count} files, every include within its layer's dependencies")
