# shake::config_model: the typed rig configuration (what every layer takes), no file or YAML
# code. shake::config: loading it from YAML, validating it, describing it.
shake_library(config_model FOLDERS config SOURCES rig_config.cpp safety_defaults.cpp stroke_check.cpp)
shake_library(config FOLDERS config
  SOURCES account_check.cpp comedi_read.cpp diagnostic.cpp did_you_mean.cpp load.cpp read_safety.cpp
          read_sections.cpp summary.cpp validate_rig.cpp validate_safety.cpp yaml_reader.cpp
  PUBLIC shake::config_model yaml-cpp
  PRIVATE Eigen3::Eigen)
