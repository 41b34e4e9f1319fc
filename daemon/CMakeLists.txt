# shake::daemon (the daemon's parts: options, real-time runner, ...) and the executables
# shaketabled and shakectl.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/rt/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/station/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
shake_library(daemon SOURCES options.cpp ${sources}
  PUBLIC shake::config shake::hal shake::control Threads::Threads spdlog::spdlog
         nlohmann_json::nlohmann_json PkgConfig::libsystemd)

add_executable(shaketabled shaketabled_main.cpp)
target_link_libraries(shaketabled PRIVATE shake::daemon)

include(GNUInstallDirs)
install(TARGETS shaketabled RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# shakectl: `shakectl <group> <verb>`, one file per command group in shakectl/.
file(GLOB shakectl_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shakectl/*.cpp)
add_executable(shakectl ${shakectl_sources})
target_link_libraries(shakectl PRIVATE shake::control nlohmann_json::nlohmann_json)
install(TARGETS shakectl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
