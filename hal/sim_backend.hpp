// SimBackend: the HAL over the simulated rig (plant_sim).
//
// Each servo cycle is read() then write(): read() samples the sensors at the current plant
// state; write() DAC-quantises the command and advances the plant by one tick (its configured
// substeps). So one read/write cycle is one plant tick, in virtual time: the plant runs as fast
// as the caller calls it. In Inactive (and Error) write() still advances the plant, with the
// valves at null, so a held table sags only by leakage; the supply follows
// set_supply_pressure_target() in every state (the pump is independent of the valve enable).
// The plant starts at its static rest state with the hydraulics off (supply 0, trapped oil).
// The fault clock of config backend.sim.faults starts at the first activate().
#pragma once

#include <memory>

#include "hal/backend.hpp"
#include "plant_sim/plant.hpp"

namespace shake::hal {

class SimBackend final : public Backend {
 public:
  SimBackend() = default;
  ~SimBackend() override;

  /// The simulated rig, for tests and diagnostics (null until configured). Not RT-shared.
  [[nodiscard]] plant::Plant* plant() { return plant_.get(); }

 protected:
  std::optional<std::string> do_configure(const config::RigConfig& rig,
                                          std::vector<std::string>& names) override;
  void do_release() override;
  std::optional<std::string> do_activate() override;
  void do_hold_null() noexcept override {}
  IoStatus do_read(SensorFrame& frame) override;
  IoStatus do_write(const std::array<double, kMaxActuators>& valve, int count) override;

 private:
  std::unique_ptr<plant::Plant> plant_;
  bool fault_clock_started_ = false;
};

}  // namespace shake::hal
