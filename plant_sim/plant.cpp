#include "plant_sim/plant.hpp"

#include <algorithm>
#include <cmath>

#include "plant_sim/plant_truth.hpp"
#include "plant_sim/static_equilibrium.hpp"

namespace shake::plant {

namespace {
RigParams make_params(const config::RigConfig& rig, const PlantOptions& o) {
  RigParams p = RigParams::from_config(simulated_truth(rig));
  p.hold_platforms = o.hold_platforms;
  return p;
}
}  // namespace

Plant::Plant(const config::RigConfig& rig, PlantOptions options)
    : params_(make_params(rig, options)),
      substeps_(options.substeps > 0 ? options.substeps : std::max(1, rig.backend.sim.substeps)),
      tick_s_(1.0 / rig.fs_hz),
      dac_{1.0, rig.sensors.valve_dac_bits},
      valve_(static_cast<std::size_t>(params_.actuator_count()), 0.0),
      supply_target_pa_(options.initial_supply_pa),
      schedule_(rig.backend.sim.faults),
      faults_(params_.actuator_count()),
      sensors_(rig.sensors, params_.actuator_count(), rig.backend.sim.seed,
               rig.backend.sim.plant_scale.accelerometer_gain) {
  const double mean = 0.5 * (rig.hydraulics.supply_pressure_pa + rig.hydraulics.return_pressure_pa);
  x_ = rest_state(params_, mean, options.initial_supply_pa);
  dx_.resize(x_.size());
  rk4_.resize(x_.size());
}

void Plant::start_fault_clock() {
  fault_clock_start_ = static_cast<std::int64_t>(tick_);
}

RigInputs Plant::inputs() const {
  RigInputs in;
  in.valve = valve_;
  in.spool_stuck = faults_.spool_stuck;
  in.supply_target_pa = std::min(supply_target_pa_, faults_.supply_ceiling_pa);
  return in;
}

void Plant::step(std::span<const double> valve_commands) {
  const std::size_t n = std::min(valve_commands.size(), valve_.size());
  for (std::size_t i = 0; i < valve_.size(); ++i) {
    const double u = i < n ? valve_commands[i] : 0.0;
    valve_[i] = std::isfinite(u) ? dac_.quantise(std::clamp(u, -1.0, 1.0)) : 0.0;
  }
  if (fault_clock_start_ >= 0) {
    const auto elapsed = static_cast<double>(static_cast<std::int64_t>(tick_) - fault_clock_start_);
    schedule_.apply_due(elapsed * tick_s_, faults_);
  }
  const RigInputs in = inputs();
  const auto f = [&](const Eigen::VectorXd& x, Eigen::VectorXd& dx) {
    rig_derivative(params_, in, x, dx);
  };
  const double h = tick_s_ / substeps_;
  for (int s = 0; s < substeps_; ++s) rk4_step(f, x_, h, rk4_);
  ++tick_;
}

void Plant::evaluate_derivative() {
  rig_derivative(params_, inputs(), x_, dx_);
}

Vec6 Plant::acceleration(int body) {
  evaluate_derivative();
  return dx_.segment<6>(params_.body_index(body) + 6);
}

void Plant::sample(SensorOutputs& out) {
  evaluate_derivative();
  sensors_.sample(params_, x_, dx_, faults_, out);
}

}  // namespace shake::plant
