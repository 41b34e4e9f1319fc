# Google Benchmark programs: speed targets are measured here, never in unit tests.
# bench/bench_<name>.cpp -> bench_<name>, linked against every project library.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS benches)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE shake::daemon benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})  # bench/tick_timing.hpp
  target_compile_definitions(${name} PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# Tuning aid: closed-loop displacement response of each DOF for a config's servo gains.
add_executable(tune_servo tune_servo.cpp)
target_link_libraries(tune_servo PRIVATE shake::daemon)
target_compile_definitions(tune_servo PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Four tables, 24 channels: identification and a campaign on sim-array4.yaml (issue 27).
add_executable(array_campaign array_campaign.cpp)
target_link_libraries(array_campaign PRIVATE shake::daemon)
target_compile_definitions(array_campaign PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Drive iteration on a real record, per line (issue 15's diagnosis and method comparison).
add_executable(iteration_study iteration_study.cpp)
target_link_libraries(iteration_study PRIVATE shake::daemon)
target_compile_definitions(iteration_study PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(iteration_study PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/

# The Comedi backend's I/O on the emulated boards (tests/comedi_emulator): needs the emulator.
if(TARGET shake_comedi_emulator)
  target_include_directories(bench_comedi_io PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_comedi_io PRIVATE
                             SHAKE_COMEDI_EMULATOR="${SHAKE_COMEDI_EMULATOR}")
  target_link_libraries(bench_comedi_io PRIVATE PkgConfig::comedilib ${CMAKE_DL_LIBS})
  add_dependencies(bench_comedi_io shake_comedi_emulator)
else()
  set_target_properties(bench_comedi_io PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# Why the vertical channels stop where they do (issue 15): noise, repeatable error,
# nonlinearity and the error's spectrum after a secant campaign on El Centro.
add_executable(vertical_floor vertical_floor.cpp)
target_link_libraries(vertical_floor PRIVATE shake::daemon)
target_compile_definitions(vertical_floor PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(vertical_floor PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/

# The paper's table, reproduced on the simulated rig (issue 15): its scenarios beside its figures.
add_executable(paper_table paper_table.cpp)
target_link_libraries(paper_table PRIVATE shake::daemon)
target_compile_definitions(paper_table PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(secant_large_error secant_large_error.cpp)
target_link_libraries(secant_large_error PRIVATE shake::daemon)
target_compile_definitions(secant_large_error PRIVATE SHAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
