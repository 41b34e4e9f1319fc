# shake::protocol (the operator protocol's one definition, linked by shaketabled and shakectl),
# shake::daemon (the daemon's parts: options, real-time runner, station, jobs, core) and the
# executables shaketabled and shakectl.
file(GLOB protocol_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/protocol/*.cpp)
add_library(shake_protocol ${protocol_sources})
add_library(shake::protocol ALIAS shake_protocol)
target_include_directories(shake_protocol PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:include/shaketable>)
target_link_libraries(shake_protocol PUBLIC shake::build_flags shake::config
                      nlohmann_json::nlohmann_json)

file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/rt/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/station/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
shake_library(daemon SOURCES options.cpp ${sources}
  PUBLIC shake::config shake::hal shake::control shake::protocol Threads::Threads
         spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::libsystemd)

add_executable(shaketabled shaketabled_main.cpp)
target_link_libraries(shaketabled PRIVATE shake::daemon)

include(GNUInstallDirs)
install(TARGETS shaketabled RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# shakectl: `shakectl <group> <verb>`, one file per command group in shakectl/.
file(GLOB shakectl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shakectl/*.cpp)
add_executable(shakectl ${shakectl_sources})
target_link_libraries(shakectl PRIVATE shake::control shake::protocol nlohmann_json::nlohmann_json
                      CLI11::CLI11)
install(TARGETS shakectl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
