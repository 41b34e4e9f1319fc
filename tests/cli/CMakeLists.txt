# Command-line contracts of the executables, run as real processes.
file(GLOB shakectl_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_shakectl_*.cpp)
add_executable(test_cli test_check_config.cpp test_preflight_cli.cpp ${shakectl_tests})
target_link_libraries(test_cli PRIVATE GTest::gtest_main shake::build_flags nlohmann_json::nlohmann_json)
target_include_directories(test_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)  # support/
target_compile_definitions(test_cli PRIVATE
  SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHAKETABLED="$<TARGET_FILE:shaketabled>"
  SHAKECTL="$<TARGET_FILE:shakectl>"
  SHAKE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  SHAKE_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
add_dependencies(test_cli shaketabled shakectl)
shake_glue_test(test_cli)
gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
