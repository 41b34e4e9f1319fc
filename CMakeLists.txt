cmake_minimum_required(VERSION 3.25)
project(shaketable VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time control of electro-hydraulic shaking tables")

# ---- options ---------------------------------------------------------------------------------
option(SHAKE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(SHAKE_SANITIZE_ADDRESS "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SHAKE_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(SHAKE_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(SHAKE_FUZZ "Also build the libFuzzer programs of tests/fuzz (clang; ASan + UBSan)" OFF)
option(SHAKE_FUZZ_REPLAY "Build the fuzz targets' replay programs as CTest tests (fuzz_replay.*)" ON)
# Build speed (docs/development.md, "Build time"): each target's sources compiled in batches,
# so that the headers (Eigen, nlohmann-json, spdlog, gtest) are parsed and their templates
# instantiated once per batch instead of once per file; lld and ccache where present.
option(SHAKE_UNITY_BUILD "Compile each target's sources in batches of SHAKE_UNITY_BATCH" ON)
set(SHAKE_UNITY_BATCH 16 CACHE STRING "Sources per unity batch")
option(SHAKE_USE_LLD "Link with lld when the compiler and the machine have it" ON)
option(SHAKE_USE_CCACHE "Compile through ccache when it is installed" ON)
include(CTest)  # defines BUILD_TESTING (ON by default)

if(SHAKE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SHAKE_FUZZ needs clang (libFuzzer): CXX=clang++ cmake ... -DSHAKE_FUZZ=ON")
endif()
if(SHAKE_FUZZ AND SHAKE_SANITIZE_THREAD)
  message(FATAL_ERROR "SHAKE_FUZZ builds with AddressSanitizer; it cannot be combined with TSan")
endif()
if(SHAKE_SANITIZE_ADDRESS AND SHAKE_SANITIZE_THREAD)
  message(FATAL_ERROR "SHAKE_SANITIZE_ADDRESS and SHAKE_SANITIZE_THREAD cannot be combined")
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_UNITY_BUILD ${SHAKE_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE ${SHAKE_UNITY_BATCH})
if(SHAKE_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(SHAKE_CCACHE ccache)
  if(SHAKE_CCACHE)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${SHAKE_CCACHE})
  endif()
endif()
if(SHAKE_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld SHAKE_HAVE_LLD)
  if(SHAKE_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

# ---- dependencies: Debian packages only; a missing one names the package to install -----------
find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "pkg-config not found: sudo apt-get install pkg-config")
endif()

macro(shake_require_package pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "${pkg} not found: sudo apt-get install ${debian}")
  endif()
endmacro()
macro(shake_require_pkgconfig module debian)
  pkg_check_modules(${module} QUIET IMPORTED_TARGET ${module})
  if(NOT ${module}_FOUND)
    message(FATAL_ERROR "${module} (pkg-config) not found: sudo apt-get install ${debian}")
  endif()
endmacro()

shake_require_package(Eigen3 libeigen3-dev 3.4 NO_MODULE)
shake_require_package(yaml-cpp libyaml-cpp-dev)
shake_require_package(spdlog libspdlog-dev)
shake_require_package(nlohmann_json nlohmann-json3-dev 3)
shake_require_package(Threads libc6-dev)
shake_require_package(CLI11 libcli11-dev)
shake_require_package(ZLIB zlib1g-dev)
# shaketable-web: Boost.Beast and Asio (header-only).
shake_require_package(Boost libboost-dev 1.74)
shake_require_pkgconfig(fftw3 libfftw3-dev)
shake_require_pkgconfig(comedilib libcomedi-dev)
shake_require_pkgconfig(libsystemd libsystemd-dev)
shake_require_pkgconfig(hdf5 libhdf5-dev)  # campaign run files (control/io/signal_file)
if(BUILD_TESTING)
  shake_require_package(GTest "libgtest-dev libgmock-dev")
endif()
if(SHAKE_BUILD_BENCH)
  shake_require_package(benchmark libbenchmark-dev)
endif()

# ---- warnings and sanitizers, carried by an INTERFACE target ---------------------------------
include(GNUInstallDirs)
add_library(shake_build_flags INTERFACE)
add_library(shake::build_flags ALIAS shake_build_flags)
target_compile_features(shake_build_flags INTERFACE cxx_std_20)
target_compile_options(shake_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion $<$<BOOL:${SHAKE_WERROR}>:-Werror>)
# Sanitizer reports are fatal (-fno-sanitize-recover): a UBSan finding fails the test that
# triggers it instead of printing a line nobody reads.
# UBSan without its null, alignment and object-size checks: ASan already reports a bad
# pointer and any access outside an object, and x86-64 loads unaligned data; those three were
# a third of the build's compile time (clang 14: 23.4 s against 16.6 s for test_control's
# largest file), the arithmetic checks (overflow, shifts, float to int, bounds, enums) are kept.
if(SHAKE_SANITIZE_ADDRESS OR SHAKE_FUZZ)
  target_compile_options(shake_build_flags INTERFACE -fsanitize=address,undefined
                         -fno-sanitize=null,alignment,object-size
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(shake_build_flags INTERFACE -fsanitize=address,undefined)
endif()
# shake_fuzz_coverage(<target> [SOURCES <file>...]): with SHAKE_FUZZ, libFuzzer's coverage
# for the code the fuzz programs feed bytes to: the whole target, or only the sources named.
# The fuzz programs share the asan stage's tree (.ci/sanitizer-env.sh), so the rest of that
# tree, where the test programs run, stays without it: coverage in every library made the ASan
# tests 30 % slower. A source given its own flag leaves its unity batch (CMake's rule).
function(shake_fuzz_coverage target)
  if(NOT SHAKE_FUZZ)
    return()
  endif()
  cmake_parse_arguments(arg "" "" "SOURCES" ${ARGN})
  if(arg_SOURCES)
    set_source_files_properties(${arg_SOURCES} TARGET_DIRECTORY ${target}
                                PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
  else()
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
if(SHAKE_SANITIZE_THREAD)
  target_compile_options(shake_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  # gcc 12 with TSan's instrumentation sees a use after free in Eigen's aligned realloc
  # (Memory.h, conservative resizing) that is not there; the other builds keep the warning,
  # and ASan would catch a real one.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(shake_build_flags INTERFACE -Wno-use-after-free)
  endif()
  target_link_options(shake_build_flags INTERFACE -fsanitize=thread)
endif()
# Hardening of the programs a lab installs (as Debian builds its packages): stack protector,
# fortified libc calls, read-only relocations bound at start. Not with a sanitizer (their
# runtimes replace the same functions).
option(SHAKE_HARDENING "Stack protector, _FORTIFY_SOURCE=2, full RELRO" ON)
if(SHAKE_HARDENING AND NOT (SHAKE_SANITIZE_ADDRESS OR SHAKE_SANITIZE_THREAD OR SHAKE_FUZZ))
  # A target that defines libc's functions itself (the emulated Comedi boards interpose read
  # and ppoll) sets SHAKE_NO_FORTIFY: glibc's fortified inline versions would clash with them.
  target_compile_options(shake_build_flags INTERFACE -fstack-protector-strong
    $<$<AND:$<NOT:$<CONFIG:Debug>>,$<NOT:$<BOOL:$<TARGET_PROPERTY:SHAKE_NO_FORTIFY>>>>:-D_FORTIFY_SOURCE=2>)
  target_link_options(shake_build_flags INTERFACE -Wl,-z,relro -Wl,-z,now)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)

# shake_library(<name> FOLDERS <path>... SOURCES ... [PUBLIC ...] [PRIVATE ...]): target
# shake_<name>, alias shake::<name>. The layering is enforced by the include path: a target
# sees only its own FOLDERS (symbolic links under build/include/<name>/) and those of the
# targets it links, so a layer that includes a header of a layer it does not depend on fails
# to compile. tests/layering.cmake checks the same rule file by file (config's types apart from
# its loader). Installed (its public headers under include/shaketable: below), exported as
# shaketable::<name>.
set(SHAKE_LIBRARIES "" CACHE INTERNAL "")
function(shake_library name)
  cmake_parse_arguments(arg "" "" "FOLDERS;SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target shake_${name})
  set(stage ${PROJECT_BINARY_DIR}/include/${name})
  foreach(folder IN LISTS arg_FOLDERS)
    get_filename_component(parent ${stage}/${folder} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    if(NOT EXISTS ${stage}/${folder})
      file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${stage}/${folder} SYMBOLIC)
    endif()
  endforeach()
  add_library(${target} ${arg_SOURCES})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${stage}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shaketable>)
  # The warnings, -Werror, sanitizers and hardening are this build's, not a consumer's: only
  # the language level is exported.
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC $<BUILD_INTERFACE:shake::build_flags> ${arg_PUBLIC}
                        PRIVATE ${arg_PRIVATE})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  add_library(shake::${name} ALIAS ${target})
  install(TARGETS ${target} EXPORT shaketableTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
  set(SHAKE_LIBRARIES ${SHAKE_LIBRARIES} ${name} CACHE INTERNAL "")
endfunction()

# Libraries, bottom layer first: config_model <- config; config_model <- servo <- control;
# config_model <- plant_sim <- hal; rt, hal, servo <- station; protocol <- socket;
# station, control <- jobs; the daemon core knows all.
add_subdirectory(config)
add_subdirectory(plant_sim)
add_subdirectory(hal)
add_subdirectory(control)
add_subdirectory(daemon)
add_subdirectory(systemd)
add_subdirectory(packaging)  # the runtime component's other files and the Debian package

# The public headers (cmake/PublicHeaders.cmake: those included from outside their module,
# and what they include), found when the install runs.
install(CODE "
  include(\"${PROJECT_SOURCE_DIR}/cmake/PublicHeaders.cmake\")
  shake_public_headers(\"${PROJECT_SOURCE_DIR}\" headers)
  foreach(header IN LISTS headers)
    get_filename_component(dir \${header} DIRECTORY)
    file(INSTALL \"${PROJECT_SOURCE_DIR}/\${header}\"
         DESTINATION \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_INCLUDEDIR}/shaketable/\${dir}\")
  endforeach()
" COMPONENT development)

# install(EXPORT): find_package(shaketable) gives shaketable::<library> to other programs.
include(CMakePackageConfigHelpers)
install(EXPORT shaketableTargets NAMESPACE shaketable::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketable COMPONENT development)
configure_package_config_file(cmake/shaketableConfig.cmake.in
  ${PROJECT_BINARY_DIR}/shaketableConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketable)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/shaketableConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/shaketableConfig.cmake
        ${PROJECT_BINARY_DIR}/shaketableConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shaketable COMPONENT development)

if(BUILD_TESTING)
  add_subdirectory(tests)  # tests/fuzz among them: the replay programs, and the fuzzers
elseif(SHAKE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SHAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
