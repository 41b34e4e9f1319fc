# shake_public_headers(<source> <out>): the headers another program may include, relative to the
# source tree. A header is public when another module includes it (another library, or the
# programs' own code: the daemon core, shakectl), or when a public header includes it; the rest
# (a library's internals, included only by its own sources and by white-box tests) stays in
# the source tree. Read from the
# includes themselves when the install runs (CMakeLists.txt), so no list is kept by hand and
# none goes stale. `source` is the source tree.
include(${CMAKE_CURRENT_LIST_DIR}/ShakeModules.cmake)

function(shake_public_headers source out)
  file(GLOB_RECURSE files RELATIVE ${source} ${source}/config/*.[ch]pp ${source}/control/*.[ch]pp
       ${source}/plant_sim/*.[ch]pp ${source}/hal/*.[ch]pp ${source}/daemon/*.[ch]pp)
  set(public "")
  set(headers "")
  foreach(file IN LISTS files)
    module_of(${file} from)
    file(STRINGS ${source}/${file} lines REGEX "^#include \"")
    set(includes "")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" header "${line}")
      if(NOT EXISTS ${source}/${header})
        continue()  # a header of tests/ or a generated one, not a library's
      endif()
      module_of(${header} to)
      if(to STREQUAL "" OR to STREQUAL "shakectl")
        continue()
      endif()
      list(APPEND includes ${header})
      if(NOT to STREQUAL from)
        list(APPEND public ${header})
      endif()
    endforeach()
    string(MAKE_C_IDENTIFIER "${file}" key)
    set(includes_${key} ${includes})
  endforeach()
  # The closure: what a public header includes is public.
  list(REMOVE_DUPLICATES public)
  set(todo ${public})
  while(todo)
    list(POP_FRONT todo header)
    string(MAKE_C_IDENTIFIER "${header}" key)
    foreach(inner IN LISTS includes_${key})
      list(FIND public ${inner} at)
      if(at EQUAL -1)
        list(APPEND public ${inner})
        list(APPEND todo ${inner})
      endif()
    endforeach()
  endwhile()
  list(SORT public)
  set(${out} ${public} PARENT_SCOPE)
endfunction()
