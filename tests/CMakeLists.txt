# One GoogleTest executable per layer; each test is a CTest test (gtest_discover_tests).
include(GoogleTest)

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
  gtest_discover_tests(test_${folder} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

# tests/support: the no-allocation guard (replaces the global allocation functions of every
# binary that links it; counting only happens while a guard is armed).
add_library(shake_test_support OBJECT support/no_alloc_guard.cpp)
add_library(shake::test_support ALIAS shake_test_support)
target_include_directories(shake_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shake_test_support PUBLIC shake::build_flags GTest::gtest)

shake_add_test_dir(config shake::config)
shake_add_test_dir(plant_sim shake::plant_sim)
shake_add_test_dir(hal shake::hal shake::test_support)
shake_add_test_dir(control shake::control shake::test_support)
shake_add_test_dir(daemon shake::daemon shake::test_support)
shake_add_test_dir(integration shake::daemon shake::test_support)
add_subdirectory(cli)
add_subdirectory(daemon_process)
add_subdirectory(fuzz)
