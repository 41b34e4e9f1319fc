include(GNUInstallDirs)
# shake::config: typed rig configuration, loaded from YAML and validated.
add_library(shake_config
  diagnostic.cpp
  did_you_mean.cpp
  load.cpp
  read_sections.cpp
  rig_config.cpp
  summary.cpp
  validate_rig.cpp
  yaml_reader.cpp)
add_library(shake::config ALIAS shake_config)
target_include_directories(shake_config PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/shaketable>)
target_link_libraries(shake_config PUBLIC shake::build_flags yaml-cpp PRIVATE Eigen3::Eigen)

install(FILES sim.yaml sim-bare.yaml comedi-example.yaml DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/shaketable/examples)
