# shake::config: typed rig configuration, loaded from YAML and validated.
include(GNUInstallDirs)
shake_library(config
  SOURCES diagnostic.cpp did_you_mean.cpp load.cpp read_safety.cpp read_sections.cpp rig_config.cpp
          safety_defaults.cpp stroke_check.cpp summary.cpp validate_rig.cpp validate_safety.cpp yaml_reader.cpp
  PUBLIC yaml-cpp
  PRIVATE Eigen3::Eigen)
install(FILES sim.yaml sim-bare.yaml comedi-example.yaml
        DESTINATION ${CMAKE_INSTALL_SYSCONFDIR}/shaketable/examples)
