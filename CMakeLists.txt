cmake_minimum_required(VERSION 3.25)
project(shaketable VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Real-time control of electro-hydraulic shaking tables")

# ---- options ---------------------------------------------------------------------------------
option(SHAKE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(SHAKE_SANITIZE_ADDRESS "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SHAKE_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(SHAKE_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(SHAKE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; ASan + UBSan)" OFF)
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
shake_require_pkgconfig(fftw3 libfftw3-dev)
shake_require_pkgconfig(comedilib libcomedi-dev)
shake_require_pkgconfig(libsystemd libsystemd-dev)
if(BUILD_TESTING)
  shake_require_package(GTest "libgtest-dev libgmock-dev")
endif()
if(SHAKE_BUILD_BENCH)
  shake_require_package(benchmark libbenchmark-dev)
endif()

# ---- warnings and sanitizers, carried by an INTERFACE target ---------------------------------
add_library(shake_build_flags INTERFACE)
add_library(shake::build_flags ALIAS shake_build_flags)
target_compile_features(shake_build_flags INTERFACE cxx_std_20)
target_compile_options(shake_build_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion $<$<BOOL:${SHAKE_WERROR}>:-Werror>)
# Sanitizer reports are fatal (-fno-sanitize-recover): a UBSan finding fails the test that
# triggers it instead of printing a line nobody reads.
if(SHAKE_SANITIZE_ADDRESS OR SHAKE_FUZZ)
  target_compile_options(shake_build_flags INTERFACE -fsanitize=address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(shake_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(SHAKE_FUZZ)
  # Coverage for libFuzzer in every library; the fuzz programs add -fsanitize=fuzzer.
  target_compile_options(shake_build_flags INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(SHAKE_SANITIZE_THREAD)
  target_compile_options(shake_build_flags INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(shake_build_flags INTERFACE -fsanitize=thread)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)

# shake_library(<folder> SOURCES ... [PUBLIC ...] [PRIVATE ...]): the library of one folder,
# target shake_<folder> with the alias shake::<folder>. A folder whose sources have not landed
# yet becomes an INTERFACE library, so that the layers above still configure.
function(shake_library folder)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target shake_${folder})
  if(arg_SOURCES)
    add_library(${target} ${arg_SOURCES})
    target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                               $<INSTALL_INTERFACE:include/shaketable>)
    target_link_libraries(${target} PUBLIC shake::build_flags ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
    target_link_libraries(${target} INTERFACE shake::build_flags ${arg_PUBLIC})
  endif()
  add_library(shake::${folder} ALIAS ${target})
endfunction()

# Libraries, bottom layer first: config -> plant_sim -> hal; config -> control; daemon knows all.
add_subdirectory(config)
add_subdirectory(plant_sim)
add_subdirectory(hal)
add_subdirectory(control)
add_subdirectory(daemon)
add_subdirectory(systemd)

if(SHAKE_FUZZ)
  add_subdirectory(tests/fuzz)  # only the fuzzers: a fuzz build runs nothing else
elseif(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(SHAKE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
