// The rig's transducers: per actuator an LVDT, a differential-pressure transducer and an
// accelerometer along the actuator axis, plus the supply-pressure transducer.
//
//     displacement = J q                      (piston from mid-stroke, m)
//     pressure     = pA - pB                  (Pa)
//     acceleration = J q'' / g                (g; kinematic: gravity is not in it, as after the
//                                              conditioning unit's DC-offset removal)
//     supply       = Ps                       (Pa, on the pressure channel's range and noise)
// Each reading: truth + bias (fault) + white Gaussian noise (noise_rms), then the ADC
// (converter.hpp) over +-range with `bits`, then a dropout (fault) if one is in force: stuck
// (the last reading before the dropout), NaN, zero, or the ADC's top code (full_scale). One seeded
// NoiseSource, drawn in a fixed order, makes the readings bit-identical for a seed.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "config/rig_config.hpp"
#include "plant_sim/converter.hpp"
#include "plant_sim/fault_schedule.hpp"
#include "plant_sim/noise_source.hpp"
#include "plant_sim/rig_model.hpp"

namespace shake::plant {

/// Where a sample lands: one entry per actuator in each span.
struct SensorOutputs {
  std::span<double> displacement_m;
  std::span<double> pressure_pa;
  std::span<double> acceleration_g;
  double supply_pressure_pa = 0;
};

class SensorModel {
 public:
  /// `accelerometer_gain`: what each accelerometer reads of its acceleration (a sensor whose
  /// calibration is off: backend.sim.plant_scale).
  SensorModel(const config::SensorsConfig& sensors, int actuators, std::uint64_t seed,
              double accelerometer_gain = 1.0);

  /// Samples state x whose derivative is dx (for the accelerations). RT-safe.
  void sample(const RigParams& p, const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
              FaultState& faults, SensorOutputs& out);

 private:
  double read(int actuator, config::SensorKind kind, double truth, FaultState& faults);

  std::array<Converter, 3> adc_;
  std::array<double, 3> noise_rms_{};
  std::array<double, 3> gain_{1.0, 1.0, 1.0};
  NoiseSource noise_;
  std::vector<double> last_;  // [actuator * 3 + kind]: the previous reading, for stuck dropouts
};

}  // namespace shake::plant
