# shake::daemon (library of the daemon's parts) and the executables shaketabled, shakectl.
add_library(shake_daemon options.cpp)
add_library(shake::daemon ALIAS shake_daemon)
target_include_directories(shake_daemon PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shake_daemon PUBLIC shake::build_flags shake::config)

add_executable(shaketabled shaketabled_main.cpp)
target_link_libraries(shaketabled PRIVATE shake::daemon)

include(GNUInstallDirs)
install(TARGETS shaketabled RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
