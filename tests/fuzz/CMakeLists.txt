# Fuzz targets: tests/fuzz/fuzz_<name>.cpp, each one LLVMFuzzerTestOneInput, built
#   - always (with the tests): as fuzz_replay_<name>, a normal program that runs the target over
#     its checked-in corpus (tests/fuzz/<name>/: seeds and the inputs that once crashed) and
#     the project's real files; CTest runs it (label fuzz_replay);
#   - with SHAKE_FUZZ=ON (clang): as fuzz_<name>, a libFuzzer program (.ci/stage-fuzz.sh), in
#     the ASan tree beside the tests, with coverage only in the code it fuzzes
#     (shake_fuzz_coverage where each library is defined).
set(fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})

# The code under test of each target (the request target: the socket's line framer and the
# protocol library, without the rest of the daemon).
set(fuzz_libs_at2 shake::control)
set(fuzz_libs_rpc3 shake::control)
set(fuzz_libs_reference_csv shake::control)
set(fuzz_libs_frf_csv shake::control)
set(fuzz_libs_state_file shake::control)
set(fuzz_libs_config shake::config)
set(fuzz_libs_request shake::socket shake::protocol)
set(fuzz_libs_campaign_folder shake::jobs PkgConfig::hdf5)
# The command handlers: a whole daemon core on the simulated rig.
set(fuzz_libs_commands shake::daemon)
# shakectl's argument parsers (an object library of daemon/CMakeLists.txt).
set(fuzz_libs_shakectl_args shake_shakectl_parsers)

# Real files each target also replays, besides its own folder.
set(fuzz_files_at2 ${PROJECT_SOURCE_DIR}/data/ground_motions
    ${PROJECT_SOURCE_DIR}/tests/control/fixtures)
set(fuzz_files_config ${PROJECT_SOURCE_DIR}/config/sim.yaml
    ${PROJECT_SOURCE_DIR}/config/sim-bare.yaml ${PROJECT_SOURCE_DIR}/config/comedi-example.yaml
    ${PROJECT_SOURCE_DIR}/tests/cli/fixtures/tabels.yaml)

set(SHAKE_FUZZ_TARGETS at2 rpc3 reference_csv frf_csv state_file config request campaign_folder
    shakectl_args commands)
set(SHAKE_FUZZ_TARGETS ${SHAKE_FUZZ_TARGETS} PARENT_SCOPE)

function(shake_fuzz_program name kind)
  set(exe ${kind}_${name})
  if(kind STREQUAL "fuzz")
    add_executable(${exe} ${fuzz_dir}/fuzz_${name}.cpp ${fuzz_sources_${name}})
    target_compile_options(${exe} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} ${fuzz_dir}/fuzz_${name}.cpp ${fuzz_dir}/replay_main.cpp
                   ${fuzz_sources_${name}})
  endif()
  target_link_libraries(${exe} PRIVATE shake::build_flags ${fuzz_libs_${name}})
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

if(SHAKE_FUZZ)
  foreach(name IN LISTS SHAKE_FUZZ_TARGETS)
    shake_fuzz_program(${name} fuzz)
  endforeach()
  list(TRANSFORM SHAKE_FUZZ_TARGETS PREPEND fuzz_ OUTPUT_VARIABLE all_fuzzers)
  add_custom_target(fuzzers DEPENDS ${all_fuzzers})
endif()
if(BUILD_TESTING AND SHAKE_FUZZ_REPLAY)
  foreach(name IN LISTS SHAKE_FUZZ_TARGETS)
    shake_fuzz_program(${name} fuzz_replay)
    set(inputs ${fuzz_files_${name}})
    foreach(sub seeds regressions)
      if(EXISTS ${fuzz_dir}/${name}/${sub})
        list(APPEND inputs ${fuzz_dir}/${name}/${sub})
      endif()
    endforeach()
    add_test(NAME fuzz_replay.${name} COMMAND fuzz_replay_${name} ${inputs})
    set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS fuzz_replay TIMEOUT 300)
  endforeach()
endif()
