# shake::plant_sim: nonlinear hydraulic model of both tables, actuators, specimen and sensors.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
shake_library(plant_sim FOLDERS plant_sim SOURCES ${sources}
              PUBLIC shake::config_model Eigen3::Eigen)
