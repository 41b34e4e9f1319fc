// Timed fault events of the simulated rig (config backend.sim.faults).
//
// Times count from the moment the fault clock starts (the HAL starts it when the backend
// activates). Events fire once, in time order, and stay in force:
//   sensor_dropout  the channel reads its last value (stuck), NaN, or zero from then on;
//   sensor_bias     adds `bias` (sensor unit) before the ADC;
//   valve_stuck     the spool freezes where it is;
//   supply_loss     the supply falls (at the configured ramp rate) to `pressure_pa` and stays
//                   at or below it whatever target is set;
//   io_hang         once: the next sensor read blocks for `duration_s` of wall-clock time, as
//                   a hung DAQ driver does (the plant stands still meanwhile); tests the
//                   servo loop's miss fault and the systemd watchdog;
//   estop           the e-stop input reads active (only the input: what the controller does
//                   about it is what the test checks), released after `duration_s` if given;
//   pressure_switch the power unit's pressure-OK contact opens.
// A dropout in mode full_scale reads the ADC's top code, as a transducer whose conditioner
// saturates (broken core or cable) does. Every kind but io_hang with `duration_s` ends after
// it (the sensor reads true again, the bias goes, the spool is free, the supply may rise, the
// contact closes): the cause gone, `reset` can be shown to recover.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::plant {

struct SensorFault {
  bool dropout = false;
  config::DropoutMode mode = config::DropoutMode::Stuck;
  double bias = 0;
};

/// Faults in force now. Sized once; indexing by actuator and config::SensorKind.
struct FaultState {
  std::vector<std::array<SensorFault, 3>> sensors;  ///< [actuator][Displacement/Pressure/Accel]
  std::vector<unsigned char> spool_stuck;           ///< per actuator
  double supply_ceiling_pa = std::numeric_limits<double>::infinity();
  double io_hang_s = 0;  ///< pending hang of the next read (taken by the HAL)
  bool estop_active = false;
  double estop_release_s = std::numeric_limits<double>::infinity();
  bool supply_ok = true;  ///< the pressure-OK contact

  explicit FaultState(int actuators = 0);
  [[nodiscard]] SensorFault& sensor(int actuator, config::SensorKind kind) {
    return sensors[static_cast<std::size_t>(actuator)][static_cast<std::size_t>(kind)];
  }
};

class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<config::FaultEvent> events);
  /// Applies every event with time_s <= t not applied yet. RT-safe (no allocation).
  void apply_due(double t, FaultState& state);
  [[nodiscard]] std::size_t fired() const { return next_; }

 private:
  struct Step {
    config::FaultEvent event;
    bool ends = false;  ///< the end of a fault with a duration
  };
  std::vector<Step> steps_;  // sorted by time
  std::size_t next_ = 0;
};

}  // namespace shake::plant
