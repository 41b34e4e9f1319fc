# shake::config_model: the typed rig configuration (what every layer takes), no file or YAML
# code. shake::config: loading it from YAML, validating it, describing it.
shake_library(config_model FOLDERS config SOURCES rig_config.cpp safety_defaults.cpp stroke_check.cpp)

# The shipped rigs, built in for the configuration reference (config_reference.hpp) so that
# `shakectl config-reference` reads no file; CMake runs again when one changes.
set(shipped_rigs sim.yaml sim-bare.yaml sim-flexible.yaml sim-6dof.yaml sim-array4.yaml comedi-example.yaml
                 comedi-emulated.yaml)
set(SHIPPED_RIGS "")
foreach(rig IN LISTS shipped_rigs)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${rig} text)
  string(FIND "${text}" ")shake_rig\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "config/${rig} holds the raw string's end ')shake_rig\"'")
  endif()
  string(APPEND SHIPPED_RIGS "      {\"${rig}\", R\"shake_rig(${text})shake_rig\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${rig})
endforeach()
set(shipped_rigs_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/shipped_rigs.cpp)
configure_file(shipped_rigs.cpp.in ${shipped_rigs_cpp} @ONLY)

shake_library(config FOLDERS config
  SOURCES account_check.cpp comedi_read.cpp config_reference.cpp diagnostic.cpp did_you_mean.cpp
          load.cpp read_safety.cpp read_sections.cpp summary.cpp validate_rig.cpp
          validate_safety.cpp yaml_reader.cpp ${shipped_rigs_cpp}
  PUBLIC shake::config_model yaml-cpp
  PRIVATE Eigen3::Eigen)
# The config fuzzer reads YAML through all of both (tests/fuzz/fuzz_config.cpp).
shake_fuzz_coverage(shake_config_model)
shake_fuzz_coverage(shake_config)
