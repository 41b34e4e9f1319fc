# The layering, checked file by file: `cmake -DSOURCE_DIR=<repo> -P tests/layering.cmake`.
#
# Every #include "<path>" of a project file must name a header of its own module or of a
# module it may depend on. The include path already refuses a folder a target does not link
# (CMakeLists.txt, shake_library); this check also separates config's types (config_model,
# which the servo thread's code links) from config's YAML loader, and gives one message per
# offending line.

# The modules, what each owns and may include: cmake/ShakeModules.cmake (the install of the
# public headers uses the same table).
include(${CMAKE_CURRENT_LIST_DIR}/../cmake/ShakeModules.cmake)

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
