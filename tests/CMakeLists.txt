# One GoogleTest executable per layer; each test is a CTest test (gtest_discover_tests).
include(GoogleTest)

# shake_glue_test(<target>): a test program whose own code is glue around the libraries (the
# daemon's unit tests, the processes they start, the CLI, the config, the HAL, the plant and
# the emulated boards) compiles without optimisation: in a quarter of the time (clang 14:
# test_daemon's largest batch 36 s against 140 s at -O2), while the code it exercises is the
# libraries', built as shipped. Not the control and integration tests, whose own code runs
# the numerics and closed loops. glibc's _FORTIFY_SOURCE needs optimisation: off there.
function(shake_glue_test target)
  target_compile_options(${target} PRIVATE -O0)
  set_target_properties(${target} PROPERTIES SHAKE_NO_FORTIFY ON)
endfunction()

# shake_add_test_dir(<folder> <libs...>): tests/<folder>/test_*.cpp -> test_<folder>.
function(shake_add_test_dir folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${folder} ${sources})
  target_link_libraries(test_${folder} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
  target_include_directories(test_${folder} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${folder} PRIVATE
    SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHAKE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/${folder}/fixtures"
    SHAKE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    SHAKE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Suites whose SetUpTestSuite identifies the rig (seconds each) run as one CTest test, one
  # process: a process per test would identify again for every test. COST starts them first.
  set(one_process ${shake_one_process_suites_${folder}})
  if(one_process)
    list(JOIN one_process ".*:" filter)
    gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${filter}.*"
                         PROPERTIES LABELS ${folder})
    foreach(suite IN LISTS one_process)
      add_test(NAME ${suite}.AllInOneProcess
               COMMAND test_${folder} --gtest_filter=${suite}.*)
      set_tests_properties(${suite}.AllInOneProcess PROPERTIES LABELS ${folder} COST 1000)
    endforeach()
  else()
    gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  endif()
endfunction()

# tests/support: the no-allocation guard (replaces the global allocation functions of every
# binary that links it; counting only happens while a guard is armed).
add_library(shake_test_support OBJECT support/no_alloc_guard.cpp)
add_library(shake::test_support ALIAS shake_test_support)
target_include_directories(shake_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shake_test_support PUBLIC shake::build_flags GTest::gtest)

shake_add_test_dir(config shake::config)
shake_glue_test(test_config)
shake_add_test_dir(plant_sim shake::plant_sim shake::config)
shake_glue_test(test_plant_sim)
shake_add_test_dir(hal shake::hal shake::config shake::test_support)
shake_glue_test(test_hal)
shake_add_test_dir(control shake::control shake::test_support)
# test_io_signal_file writes a foreign HDF5 file of its own.
target_link_libraries(test_control PRIVATE PkgConfig::hdf5)
shake_add_test_dir(daemon shake::daemon shake::test_support)
shake_add_test_dir(web shake::web)
shake_glue_test(test_web)
shake_glue_test(test_daemon)
set(shake_one_process_suites_integration ClosedLoop RealRecord FlexibleDeck Every/FlexibleDeckRecord)
shake_add_test_dir(integration shake::daemon shake::test_support)
# The tsan stage's program: the no-allocation guard's own tests, and the test files whose code
# runs on more than one thread (the RT runner and its rings, the latency record, the socket server, the rig session, a campaign
# through the servo thread), without the single-threaded rest of test_daemon and
# test_integration, which that stage would build under TSan only to leave out.
if(SHAKE_SANITIZE_THREAD)
  add_executable(test_threads
    daemon/test_rt_no_alloc_guard.cpp daemon/test_rt_runner.cpp daemon/test_rt_periodic_loop.cpp
    daemon/test_rt_spsc_ring.cpp
    daemon/test_rt_latency_stats.cpp daemon/test_socket_server.cpp
    integration/test_rig_session.cpp integration/test_campaign_bare.cpp)
  target_link_libraries(test_threads PRIVATE shake::daemon shake::test_support GTest::gtest_main
                        GTest::gmock)
  target_include_directories(test_threads PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_threads PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHAKE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/integration/fixtures"
    SHAKE_DATA_DIR="${PROJECT_SOURCE_DIR}/data" SHAKE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  shake_glue_test(test_threads)
  gtest_discover_tests(test_threads DISCOVERY_TIMEOUT 60 PROPERTIES LABELS threads)
endif()
add_subdirectory(cli)
add_subdirectory(daemon_process)
add_subdirectory(comedi_emulator)

# The layering: every project file includes only its layer's dependencies; and the check
# itself fails on a lower layer that includes a higher one.
add_test(NAME layering.IncludesFollowTheLayers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
add_test(NAME layering.APlantSimFileThatIncludesTheIterationFails
         COMMAND ${CMAKE_COMMAND} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR} -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering_selftest.cmake)
set_tests_properties(layering.APlantSimFileThatIncludesTheIterationFails PROPERTIES
  PASS_REGULAR_EXPRESSION "plant_sim/bad.cpp: includes control/iterate/drive_iterator.hpp")
set_tests_properties(layering.IncludesFollowTheLayers
                     layering.APlantSimFileThatIncludesTheIterationFails PROPERTIES LABELS layering)

# install(EXPORT): the libraries installed into a temporary prefix, and a program of its own
# (tests/install) built against them with find_package(shaketable) and run. Not in the
# sanitizer builds: their archives need the sanitizer's runtime at link, which the exported
# targets rightly do not carry (they hold no build-only flags); the install is the same.
if(NOT (SHAKE_SANITIZE_ADDRESS OR SHAKE_SANITIZE_THREAD OR SHAKE_FUZZ))
  add_test(NAME install.AnotherProgramLinksTheInstalledLibraries
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_SOURCE_DIR}/install ${CMAKE_CURRENT_BINARY_DIR}/install-test
                   ${PROJECT_SOURCE_DIR}/config/sim.yaml)
  set_tests_properties(install.AnotherProgramLinksTheInstalledLibraries PROPERTIES
                       LABELS install TIMEOUT 600)
endif()

add_subdirectory(fuzz)

# tests/web: shaketable-web in Debian's Chromium (playwright-core and uPlot from
# tests/web/package-lock.json, installed by .ci/install-deps.sh). One process: the daemon,
# the console and the browser are started once for all of its checks.
find_program(SHAKE_NODE node REQUIRED)
set(web_env SHAKE_SOURCE_DIR=${PROJECT_SOURCE_DIR} SHAKE_BUILD_DIR=${PROJECT_BINARY_DIR}
    SHAKE_WEB_OUT=${CMAKE_CURRENT_BINARY_DIR}/web-console)
add_test(NAME WebConsole.InChromium
         COMMAND ${SHAKE_NODE} --test --test-concurrency=1 ${CMAKE_CURRENT_SOURCE_DIR}/web/console.test.mjs)
add_test(NAME WebConsole.VendoredUplotIsTheLockedPackage
         COMMAND ${SHAKE_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/web/vendored.test.mjs)
set_tests_properties(WebConsole.InChromium WebConsole.VendoredUplotIsTheLockedPackage PROPERTIES
                     ENVIRONMENT "${web_env}" LABELS web TIMEOUT 300)
set_tests_properties(WebConsole.InChromium PROPERTIES COST 900)
