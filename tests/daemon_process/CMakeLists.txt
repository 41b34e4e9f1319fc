# The real shaketabled process over its socket: simulated bare tables, virtual time, a
# temporary socket and data folder per test. The tests on the real clock (test_realclock_*)
# are a program of their own, label `realclock` (not `daemon_process`), each run alone
# (RUN_SERIAL): their margins are wall-clock ones, and the rest of the suite would load the
# machine under them.
file(GLOB daemon_process_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
file(GLOB realclock_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_realclock_*.cpp)
list(REMOVE_ITEM daemon_process_tests ${realclock_tests})

function(shake_daemon_process_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main shake::build_flags shake::control
                        nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHAKETABLED="$<TARGET_FILE:shaketabled>"
    SHAKECTL="$<TARGET_FILE:shakectl>")
  add_dependencies(${name} shaketabled shakectl)
  shake_glue_test(${name})
endfunction()

shake_daemon_process_test(test_daemon_process ${daemon_process_tests})
gtest_discover_tests(test_daemon_process DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-CampaignReport.*:CampaignReportFolder.*"
                     PROPERTIES LABELS daemon_process TIMEOUT 120)
# One campaign for every `shakectl report` test (test_campaign_report.cpp): the folder test
# makes it, the others require it as a CTest fixture and read copies.
set(report_folder "SHAKE_CAMPAIGN_REPORT_FOLDER=${CMAKE_CURRENT_BINARY_DIR}/campaign-report")
gtest_discover_tests(test_daemon_process DISCOVERY_TIMEOUT 60 TEST_FILTER "CampaignReportFolder.*"
                     PROPERTIES LABELS daemon_process TIMEOUT 120 ENVIRONMENT "${report_folder}"
                                FIXTURES_SETUP campaign_report_folder)
gtest_discover_tests(test_daemon_process DISCOVERY_TIMEOUT 60 TEST_FILTER "CampaignReport.*"
                     PROPERTIES LABELS daemon_process TIMEOUT 120 ENVIRONMENT "${report_folder}"
                                FIXTURES_REQUIRED campaign_report_folder)
shake_daemon_process_test(test_daemon_realclock ${realclock_tests})
gtest_discover_tests(test_daemon_realclock DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS realclock TIMEOUT 120 RUN_SERIAL TRUE)
