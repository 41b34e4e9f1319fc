# shake::servo: what the servo thread runs (control/servo: inner loop, kinematics, drive
# buffer; control/safety: the monitor that trips); fixed-size Eigen, no files, no strings on
# its path, links no loader.
# shake::control: signal (FFT, Welch, filters), identify (H1 FRF), iterate (traditional and
# adaptive drive iteration), reference (loaders, conditioning), metrics, io (text, CSV, the
# HDF5 run files of campaigns: libhdf5 and zlib, private); every other folder of
# control/ that lands later joins it.
file(GLOB servo_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/servo/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/safety/*.cpp)
shake_library(servo FOLDERS control/servo control/safety SOURCES ${servo_sources}
              PUBLIC shake::config_model Eigen3::Eigen)

file(GLOB folders LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*)
set(control_folders "")
set(control_sources "")
foreach(f IN LISTS folders)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${f} AND NOT f STREQUAL "servo" AND NOT f STREQUAL "safety")
    list(APPEND control_folders control/${f})
    file(GLOB s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f}/*.cpp)
    list(APPEND control_sources ${s})
  endif()
endforeach()
shake_library(control FOLDERS ${control_folders} SOURCES ${control_sources}
              PUBLIC shake::config shake::servo Eigen3::Eigen PkgConfig::fftw3
              PRIVATE PkgConfig::hdf5 ZLIB::ZLIB)
# What the fuzz programs feed bytes to (tests/fuzz): the record and reference readers and their
# conditioning, the FRF file and its checks, the iteration state file, the text and CSV layers.
# Not the iteration and signal kernels, which the ASan tests run at length.
file(GLOB reference_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/reference/*.cpp)
list(REMOVE_ITEM reference_sources ${CMAKE_CURRENT_SOURCE_DIR}/reference/synthetic_earthquake.cpp)
shake_fuzz_coverage(shake_control SOURCES ${reference_sources} identify/frf_csv.cpp
  identify/frf_check.cpp identify/impedance.cpp iterate/state_file.cpp io/text_file.cpp
  io/csv_table.cpp io/shuffle_deflate.cpp io/signal_file.cpp io/hdf5_file.cpp)
