# The daemon's layers, bottom first, each a library of its own folder:
#   shake::rt        daemon/rt       real-time runner: clocks, hardening, SCHED_FIFO thread, rings
#   shake::station   daemon/station  the servo thread's tick body and the rig session
#   shake::protocol  daemon/protocol the operator protocol's one definition (shaketabled and
#                                    shakectl both link it)
#   shake::socket    daemon/lib      the Unix socket server and line framing
#   shake::jobs      daemon/jobs     identification, campaign folder, servo response
#   shake::daemon    daemon/core     the daemon core: commands, workers, telemetry, supervisor
# and the executables shaketabled and shakectl.
macro(shake_folder_sources var folder)
  file(GLOB ${var} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
endmacro()
shake_folder_sources(rt_sources rt)
shake_library(rt FOLDERS daemon/rt SOURCES ${rt_sources}
              PUBLIC shake::config_model Threads::Threads spdlog::spdlog
                     nlohmann_json::nlohmann_json)
shake_folder_sources(station_sources station)
shake_library(station FOLDERS daemon/station SOURCES ${station_sources}
              PUBLIC shake::rt shake::hal shake::servo)
shake_folder_sources(protocol_sources protocol)
shake_library(protocol FOLDERS daemon/protocol SOURCES ${protocol_sources}
              PUBLIC shake::config nlohmann_json::nlohmann_json)
shake_folder_sources(socket_sources lib)
shake_library(socket FOLDERS daemon/lib SOURCES ${socket_sources} PUBLIC shake::protocol shake::rt)
# The request fuzzer: socket bytes through the line framer into the protocol's parser.
shake_fuzz_coverage(shake_protocol)
shake_fuzz_coverage(shake_socket SOURCES lib/line_framer.cpp)
shake_folder_sources(jobs_sources jobs)
shake_library(jobs FOLDERS daemon/jobs SOURCES ${jobs_sources}
              PUBLIC shake::station shake::control nlohmann_json::nlohmann_json)
# summary.json's provenance: the version and the git revision this tree was configured from.
execute_process(COMMAND git -C ${PROJECT_SOURCE_DIR} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE shake_git_revision OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE shake_git_status)
if(NOT shake_git_status EQUAL 0 OR shake_git_revision STREQUAL "")
  set(shake_git_revision unknown)
endif()
set_source_files_properties(jobs/provenance.cpp TARGET_DIRECTORY shake_jobs PROPERTIES
  COMPILE_DEFINITIONS "SHAKE_VERSION=\"${PROJECT_VERSION}\";SHAKE_GIT_REVISION=\"${shake_git_revision}\"")
# The campaign-folder fuzzer: what --resume reads back. Only these sources: coverage (with
# its comparison hooks) in the whole of shake_jobs and shake_daemon went with the ASan tests,
# which share the tree, taking 208 s against 111 s (on a host also slower then: TSan 1.3x).
shake_fuzz_coverage(shake_jobs SOURCES jobs/campaign_record.cpp jobs/campaign_summary.cpp
                    jobs/run_files.cpp)
shake_folder_sources(core_sources core)
shake_library(daemon FOLDERS daemon/core daemon/options.hpp SOURCES options.cpp ${core_sources}
  PUBLIC shake::jobs shake::socket shake::protocol shake::config spdlog::spdlog
         PkgConfig::libsystemd
  PRIVATE CLI11::CLI11)
# The command fuzzer: the handlers after parsing (these sources only, as for shake_jobs).
shake_fuzz_coverage(shake_daemon SOURCES core/daemon_core.cpp core/immediate_commands.cpp
                    core/file_commands.cpp core/job_commands.cpp core/valve_command.cpp)

add_executable(shaketabled shaketabled_main.cpp)
target_link_libraries(shaketabled PRIVATE shake::daemon)

include(GNUInstallDirs)
install(TARGETS shaketabled RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR} COMPONENT runtime)

# shakectl: the daemon's commands from the protocol table, and the offline groups (one file
# per group in shakectl/).
shake_folder_sources(shakectl_sources shakectl)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include/shakectl/daemon)
if(NOT EXISTS ${PROJECT_BINARY_DIR}/include/shakectl/daemon/shakectl)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/shakectl
       ${PROJECT_BINARY_DIR}/include/shakectl/daemon/shakectl SYMBOLIC)
endif()
# Its argument parsers, compiled once for shakectl and the shakectl_args fuzz target.
set(shakectl_parsers ${CMAKE_CURRENT_SOURCE_DIR}/shakectl/socket_cli.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/shakectl/arguments.cpp)
list(REMOVE_ITEM shakectl_sources ${shakectl_parsers})
add_library(shake_shakectl_parsers OBJECT ${shakectl_parsers})
target_include_directories(shake_shakectl_parsers PUBLIC ${PROJECT_BINARY_DIR}/include/shakectl)
target_link_libraries(shake_shakectl_parsers PUBLIC shake::build_flags shake::control
                      shake::protocol CLI11::CLI11)
shake_fuzz_coverage(shake_shakectl_parsers)
add_executable(shakectl ${shakectl_sources})
target_link_libraries(shakectl PRIVATE shake_shakectl_parsers shake::control shake::protocol
                      CLI11::CLI11)
# `shakectl report` carries its matplotlib script (a header made from the .py at configure time).
set(report_script ${CMAKE_CURRENT_SOURCE_DIR}/shakectl/report/campaign_report.py)
file(READ ${report_script} REPORT_SCRIPT)
configure_file(shakectl/report_script.hpp.in
               ${PROJECT_BINARY_DIR}/include/shakectl/generated/report_script.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${report_script})
install(TARGETS shakectl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# shaketable-web: the operator's console, a client of the socket like shakectl (web/). Its page
# (web/page/) is compiled in: it serves itself, with no network and no files to install.
set(web_page_files index.html console.js console.css vendor/uPlot.iife.min.js
    vendor/uPlot.min.css vendor/LICENSE.uPlot)
list(TRANSFORM web_page_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/page/ OUTPUT_VARIABLE web_page_paths)
list(JOIN web_page_files "," web_page_list)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/web/page -DFILES=${web_page_list}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${web_page_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the console's page" VERBATIM)
shake_folder_sources(web_sources web)
list(FILTER web_sources EXCLUDE REGEX "shaketable_web_main\\.cpp$")
# Two libraries: what runs for every sample and message (the daemon's lines parsed, envelopes,
# the hub, the rules) and Boost.Beast's HTTP and WebSocket sessions. Both are optimised: with
# the sessions at -O0 (their templates cost 62 s of CPU at -O2 against 21 s, clang 14) the
# console took 7-9 % of a core with 1-50 browsers against 3-5 %, beside the servo loop
# (docs/results/web-console-load.md).
set(web_session_sources ${web_sources})
list(FILTER web_session_sources INCLUDE REGEX "/(http_session|ws_session|report_runner)\\.cpp$")
list(REMOVE_ITEM web_sources ${web_session_sources})
add_library(shake_web_core STATIC ${web_sources})
target_include_directories(shake_web_core PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(shake_web_core PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW)
target_link_libraries(shake_web_core PUBLIC shake::build_flags Boost::headers
                      nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads crypt
                      PRIVATE CLI11::CLI11)
add_library(shake_web STATIC ${web_session_sources} ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_library(shake::web ALIAS shake_web)
target_link_libraries(shake_web PUBLIC shake_web_core)
add_executable(shaketable-web web/shaketable_web_main.cpp)
target_link_libraries(shaketable-web PRIVATE shake::web)
install(TARGETS shaketable-web RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
