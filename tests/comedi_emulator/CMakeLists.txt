# The emulated Comedi boards (emulator.hpp): a shared library loaded with LD_PRELOAD in place
# of libcomedi into test programs and into shaketabled (tests/emulated-rig.sh). The product
# never links it. plant_sim and the config loader are linked in whole and hidden
# (--exclude-libs), so the library carries its own copy and exports only comedilib's
# functions and its controls (emu_control.h).
add_library(shake_comedi_emulator SHARED emu_api.cpp emu_board.cpp emu_command.cpp emu_control.cpp emulator.cpp
            emu_rig.cpp)
set_target_properties(shake_comedi_emulator PROPERTIES OUTPUT_NAME shake_comedi_emulator
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      SHAKE_NO_FORTIFY ON)
# The static libraries it takes in must be position-independent (a no-op cost on x86-64).
set_target_properties(shake_config shake_config_model shake_plant_sim PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)
target_link_libraries(shake_comedi_emulator PRIVATE shake::config shake::plant_sim
                      PkgConfig::comedilib)
# -z defs only without sanitizers: their runtimes live in the executable that loads the library.
if(SHAKE_SANITIZE_ADDRESS OR SHAKE_SANITIZE_THREAD OR SHAKE_FUZZ)
  target_link_options(shake_comedi_emulator PRIVATE -Wl,--exclude-libs,ALL)
else()
  target_link_options(shake_comedi_emulator PRIVATE -Wl,--exclude-libs,ALL -Wl,-z,defs)
endif()

# Tests through the emulated boards: the backend as shipped (linked with the real libcomedi),
# the emulator preloaded over it.
file(GLOB emulated_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_comedi_emulated ${emulated_tests})
target_link_libraries(test_comedi_emulated PRIVATE shake::hal shake::rt shake::config shake::test_support
                      GTest::gtest_main ${CMAKE_DL_LIBS})
target_include_directories(test_comedi_emulated PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_comedi_emulated PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_comedi_emulated shake_comedi_emulator)
shake_glue_test(test_comedi_emulated)
set(SHAKE_COMEDI_EMULATOR ${CMAKE_CURRENT_BINARY_DIR}/libshake_comedi_emulator.so
    CACHE INTERNAL "the emulated Comedi boards, for LD_PRELOAD")
# The rig file (SHAKE_EMU_RIG) is set by the tests themselves (emulated_board.hpp).
# Suites named *RealClock scan on the wall clock: run alone (RUN_SERIAL); their one label
# (gtest_discover_tests takes one) matches both -L comedi_emulated and -L realclock.
gtest_discover_tests(test_comedi_emulated DISCOVERY_TIMEOUT 60 TEST_FILTER "-*RealClock.*"
  PROPERTIES LABELS comedi_emulated ENVIRONMENT "LD_PRELOAD=${SHAKE_COMEDI_EMULATOR}")
gtest_discover_tests(test_comedi_emulated DISCOVERY_TIMEOUT 60 TEST_FILTER "*RealClock.*"
  PROPERTIES LABELS comedi_emulated_realclock RUN_SERIAL TRUE
  ENVIRONMENT "LD_PRELOAD=${SHAKE_COMEDI_EMULATOR}")

# shaketabled on the emulated boards (the real clock; the emulator preloaded into the daemon
# only, by the test), and `shakectl commission` against it; run alone, as the real-clock tests
# are. Not in the sanitizer stages:
# a preloaded library comes before their runtimes, which they refuse.
add_executable(test_emulated_daemon daemon/test_emulated_daemon.cpp
               daemon/test_emulated_commission.cpp)
target_link_libraries(test_emulated_daemon PRIVATE GTest::gtest_main shake::build_flags
                      nlohmann_json::nlohmann_json)
target_include_directories(test_emulated_daemon PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_emulated_daemon PRIVATE
  SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SHAKE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  SHAKETABLED="$<TARGET_FILE:shaketabled>" SHAKECTL="$<TARGET_FILE:shakectl>"
  SHAKE_COMEDI_EMULATOR="${SHAKE_COMEDI_EMULATOR}")
add_dependencies(test_emulated_daemon shaketabled shakectl shake_comedi_emulator)
shake_glue_test(test_emulated_daemon)
gtest_discover_tests(test_emulated_daemon DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS comedi_emulated TIMEOUT 120 RUN_SERIAL TRUE)

# The closed loop through the emulated boards, in process (RigSession in virtual time).
add_executable(test_emulated_campaign campaign/test_emulated_campaign.cpp
               campaign/test_emulated_daq_session.cpp campaign/test_emulated_io_policy.cpp)
target_link_libraries(test_emulated_campaign PRIVATE shake::daemon GTest::gtest_main)
target_include_directories(test_emulated_campaign PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_emulated_campaign PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_emulated_campaign shake_comedi_emulator)
shake_glue_test(test_emulated_campaign)
gtest_discover_tests(test_emulated_campaign DISCOVERY_TIMEOUT 60 TEST_FILTER "-*RealClock.*"
  PROPERTIES LABELS comedi_emulated TIMEOUT 600 ENVIRONMENT "LD_PRELOAD=${SHAKE_COMEDI_EMULATOR}")
gtest_discover_tests(test_emulated_campaign DISCOVERY_TIMEOUT 60 TEST_FILTER "*RealClock.*"
  PROPERTIES LABELS comedi_emulated_realclock TIMEOUT 600 RUN_SERIAL TRUE
  ENVIRONMENT "LD_PRELOAD=${SHAKE_COMEDI_EMULATOR}")
