#include "hal/sim_backend.hpp"

#include <time.h>

#include <cerrno>
#include <span>

namespace shake::hal {

SimBackend::~SimBackend() = default;

std::optional<std::string> SimBackend::do_configure(const config::RigConfig& rig,
                                                    std::vector<std::string>& names) {
  if (rig.actuator_count() > kMaxActuators) {
    return "configure: " + std::to_string(rig.actuator_count()) + " actuators in " +
           rig.source_file + ", at most " + std::to_string(kMaxActuators) + " fit a frame";
  }
  for (const auto& t : rig.tables) {
    for (const auto& a : t.actuators) names.push_back(a.name);
  }
  plant_ = std::make_unique<plant::Plant>(rig);
  plant_->set_supply_target(supply_pressure_target());
  fault_clock_started_ = false;
  return std::nullopt;
}

void SimBackend::do_release() {
  plant_.reset();
}

std::optional<std::string> SimBackend::do_activate() {
  if (!fault_clock_started_) {
    plant_->start_fault_clock();
    fault_clock_started_ = true;
  }
  return std::nullopt;
}

IoStatus SimBackend::do_read(SensorFrame& frame) {
  if (const double hang = plant_->take_io_hang_s(); hang > 0.0) {
    // The io_hang fault: this read blocks as a hung driver's would.
    const auto ns = static_cast<long long>(hang * 1e9);
    timespec t{static_cast<time_t>(ns / 1000000000LL), static_cast<long>(ns % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, 0, &t, &t) == EINTR) {
    }
  }
  const auto n = static_cast<std::size_t>(plant_->actuator_count());
  plant::SensorOutputs out{std::span<double>(frame.displacement_m.data(), n),
                           std::span<double>(frame.pressure_pa.data(), n),
                           std::span<double>(frame.acceleration_g.data(), n), 0.0};
  plant_->sample(out);
  frame.supply_pressure_pa = out.supply_pressure_pa;
  frame.estop_active = plant_->faults().estop_active;
  frame.supply_ok = plant_->faults().supply_ok;
  frame.tick = plant_->tick();
  frame.time_s = plant_->time_s();
  return IoStatus::Ok;
}

IoStatus SimBackend::do_write(const std::array<double, kMaxActuators>& valve, int count) {
  plant_->set_supply_target(supply_pressure_target());
  plant_->step(std::span<const double>(valve.data(), static_cast<std::size_t>(count)));
  return IoStatus::Ok;
}

}  // namespace shake::hal
