# shake::daemon (the daemon's parts: options, real-time runner, ...) and the executables
# shaketabled and shakectl.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/rt/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/station/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/jobs/*.cpp)
shake_library(daemon SOURCES options.cpp ${sources}
  PUBLIC shake::config shake::hal shake::control Threads::Threads spdlog::spdlog
         nlohmann_json::nlohmann_json PkgConfig::libsystemd)

add_executable(shaketabled shaketabled_main.cpp)
target_link_libraries(shaketabled PRIVATE shake::daemon)

include(GNUInstallDirs)
install(TARGETS shaketabled RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
