// The simulated rig, tick by tick: what the simulated HAL backend drives.
//
// One tick (1 / fs): DAC-quantise the valve commands, fire the faults that are due, then
// integrate rig_model.hpp over the tick with `substeps` RK4 steps (rk4.hpp), inputs held
// (zero-order hold, as a DAC does). sample() reads the sensors at the current state
// (sensor_model.hpp). The plant starts in its static rest state (static_equilibrium.hpp) with
// the trapped chamber pressures of a rig last run at its nominal supply, the supply itself at
// `initial_supply_pa` (0: hydraulics off) and the target equal to it.
// Construction allocates everything; step(), sample() and the setters never allocate.
//
// Substeps (config backend.sim.substeps, 3 on the shipped rigs): the fastest modes of the rig
// are below ~400 rad/s (spool 754 rad/s), so RK4 at h = 1/3 ms is accurate: halving the step
// changes a 1 s response by < 0.1 % even for a bang-bang drive into the end stops
// (tests/plant_sim/test_substeps.cpp). The stiffest corner is the laminar patch of the orifice
// law (valve open, chamber pressure within 0.2 MPa of supply or tank, smallest chamber):
// |lambda| <= ~7000 1/s, so |lambda h| = 2.3 stays inside RK4's real-axis limit 2.78 at 3
// substeps but not at 2. 10 substeps cost about 2x the 10 us per tick budget (bench_plant).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "config/rig_config.hpp"
#include "plant_sim/fault_schedule.hpp"
#include "plant_sim/rig_model.hpp"
#include "plant_sim/rk4.hpp"
#include "plant_sim/sensor_model.hpp"

namespace shake::plant {

struct PlantOptions {
  double initial_supply_pa = 0.0;
  bool hold_platforms = false;  ///< platforms clamped at rest (specimen studies)
  int substeps = 0;             ///< 0: config backend.sim.substeps
};

class Plant {
 public:
  explicit Plant(const config::RigConfig& rig, PlantOptions options = {});

  [[nodiscard]] int actuator_count() const { return params_.actuator_count(); }
  [[nodiscard]] int substeps() const { return substeps_; }
  [[nodiscard]] double tick_s() const { return tick_s_; }
  [[nodiscard]] std::uint64_t tick() const { return tick_; }
  [[nodiscard]] double time_s() const { return static_cast<double>(tick_) * tick_s_; }

  /// Supply-pressure target (the pump / unloading valve set-point). RT-safe.
  void set_supply_target(double pa) { supply_target_pa_ = pa; }
  [[nodiscard]] double supply_target() const { return supply_target_pa_; }
  /// Starts the fault clock: config fault times count from the next tick. RT-safe.
  void start_fault_clock();

  /// Advances one tick with these valve commands (-1..1, one per actuator; non-finite = null).
  void step(std::span<const double> valve_commands);
  /// Sensor readings at the current state.
  void sample(SensorOutputs& out);

  // ---- truth, for tests and diagnostics ----
  [[nodiscard]] const RigParams& params() const { return params_; }
  [[nodiscard]] const Eigen::VectorXd& state() const { return x_; }
  void set_state(const Eigen::VectorXd& x) { x_ = x; }
  [[nodiscard]] Vec6 pose(int body) const { return x_.segment<6>(params_.body_index(body)); }
  [[nodiscard]] Vec6 velocity(int body) const {
    return x_.segment<6>(params_.body_index(body) + 6);
  }
  /// Generalised acceleration of a body at the current state and last inputs.
  [[nodiscard]] Vec6 acceleration(int body);
  [[nodiscard]] double elongation(int actuator) const {
    return actuator_elongation(params_, x_, actuator);
  }
  [[nodiscard]] double supply_pressure() const { return x_[RigParams::supply_index()]; }
  [[nodiscard]] const FaultState& faults() const { return faults_; }
  /// The pending io_hang fault's duration (s, wall clock), cleared by the call.
  double take_io_hang_s() { return std::exchange(faults_.io_hang_s, 0.0); }
  [[nodiscard]] std::span<const double> applied_valve() const { return valve_; }

 private:
  [[nodiscard]] RigInputs inputs() const;
  void evaluate_derivative();

  RigParams params_;
  int substeps_ = 1;
  double tick_s_ = 1e-3;
  Converter dac_;
  std::vector<double> valve_;
  double supply_target_pa_ = 0;
  std::uint64_t tick_ = 0;
  std::int64_t fault_clock_start_ = -1;
  FaultSchedule schedule_;
  FaultState faults_;
  SensorModel sensors_;
  Eigen::VectorXd x_;
  Eigen::VectorXd dx_;
  Rk4Workspace<Eigen::VectorXd> rk4_;
};

}  // namespace shake::plant
