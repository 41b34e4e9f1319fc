# shake::control: servo (inner loop), signal (FFT, Welch, filters), identify (H1 FRF),
# iterate (traditional and adaptive drive iteration), reference (loaders, conditioning),
# metrics (RMSE, response spectra). One sub-folder per part, one library.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
shake_library(control SOURCES ${sources} PUBLIC shake::config Eigen3::Eigen PkgConfig::fftw3)
