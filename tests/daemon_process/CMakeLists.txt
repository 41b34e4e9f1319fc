# The real shaketabled process over its socket: simulated bare tables, virtual time, a
# temporary socket and data folder per test.
file(GLOB daemon_process_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_daemon_process ${daemon_process_tests})
target_link_libraries(test_daemon_process PRIVATE GTest::gtest_main shake::build_flags shake::control
                      nlohmann_json::nlohmann_json)
target_include_directories(test_daemon_process PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(test_daemon_process PRIVATE
  SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAKETABLED="$<TARGET_FILE:shaketabled>"
  SHAKECTL="$<TARGET_FILE:shakectl>")
add_dependencies(test_daemon_process shaketabled shakectl)
gtest_discover_tests(test_daemon_process DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS daemon_process TIMEOUT 120)
