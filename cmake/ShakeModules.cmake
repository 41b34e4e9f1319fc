# The project's modules (one a library, but config_model and config share config/, servo and
# control share control/): the files each owns, the modules each may include, and
# module_of(path out). Used by tests/layering.cmake (the layering, file by file) and by the
# install of the public headers (CMakeLists.txt).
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
set(owns_web "daemon/web/")
# most specific first: a path belongs to the first module whose prefix it starts with
set(modules config_model config servo control plant_sim hal rt station protocol socket jobs
    core shakectl web)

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
# shaketable-web: a client of the socket's JSON lines, like socat; none of the daemon's code.
set(may_web "")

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
