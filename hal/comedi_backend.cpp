#include "hal/comedi_backend.hpp"

#include <comedilib.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shake::hal {

namespace {

std::string comedi_error() {
  return comedi_strerror(comedi_errno());
}

bool read_input(const ComediBackend::Bound& b, double& value) {
  lsampl_t raw = 0;
  if (comedi_data_read(b.device, b.subdevice, b.channel, b.range, AREF_GROUND, &raw) < 0) {
    return false;
  }
  auto* rng = static_cast<comedi_range*>(const_cast<void*>(b.range_info));
  value = comedi_to_phys(raw, rng, b.maxdata) * b.scale + b.offset;
  return true;
}

bool write_output(const ComediBackend::Bound& b, double command) {
  auto* rng = static_cast<comedi_range*>(const_cast<void*>(b.range_info));
  const double volts = b.scale * (command + b.offset);
  const lsampl_t raw = comedi_from_phys(std::isfinite(volts) ? volts : 0.0, rng, b.maxdata);
  return comedi_data_write(b.device, b.subdevice, b.channel, b.range, AREF_GROUND, raw) >= 0;
}

}  // namespace

ComediBackend::~ComediBackend() {
  do_release();
}

std::optional<std::string> ComediBackend::bind_one(const std::string& where,
                                                   const config::ComediChannel& c, Bound& b) {
  auto it = devices_.find(c.device);
  if (it == devices_.end()) {
    comedi_t* dev = comedi_open(c.device.c_str());
    if (dev == nullptr) return where + ": cannot open " + c.device + ": " + comedi_error();
    it = devices_.emplace(c.device, dev).first;
  }
  b.device = it->second;
  b.subdevice = static_cast<unsigned>(c.subdevice);
  b.channel = static_cast<unsigned>(c.channel);
  b.range = static_cast<unsigned>(c.range);
  b.scale = c.scale;
  b.offset = c.offset;
  b.maxdata = comedi_get_maxdata(b.device, b.subdevice, b.channel);
  comedi_range* rng = comedi_get_range(b.device, b.subdevice, b.channel, b.range);
  if (b.maxdata == 0 || rng == nullptr) {
    return where + ": " + c.device + " subdevice " + std::to_string(c.subdevice) + " channel " +
           std::to_string(c.channel) + " range " + std::to_string(c.range) + ": " + comedi_error();
  }
  b.range_info = rng;
  return std::nullopt;
}

std::optional<std::string> ComediBackend::bind(const config::RigConfig& rig, const std::string& key,
                                               const std::vector<config::ComediChannel>& map,
                                               const std::vector<std::string>& names,
                                               std::vector<Bound>& out) {
  const std::string path = rig.source_file + ": backend.comedi." + key;
  if (map.size() != names.size()) {
    return path + ": " + std::to_string(map.size()) + " channels for " +
           std::to_string(names.size()) + " actuators (one per actuator, in actuator order)";
  }
  out.assign(map.size(), Bound{});
  for (std::size_t i = 0; i < map.size(); ++i) {
    const std::string where = path + "[" + std::to_string(i) + "] (" + names[i] + ")";
    if (auto err = bind_one(where, map[i], out[i])) return err;
  }
  return std::nullopt;
}

std::optional<std::string> ComediBackend::do_configure(const config::RigConfig& rig,
                                                       std::vector<std::string>& names) {
  for (const auto& t : rig.tables) {
    for (const auto& a : t.actuators) names.push_back(a.name);
  }
  const auto& m = rig.backend.comedi;
  if (auto e = bind(rig, "valve_outputs", m.valve_outputs, names, valves_)) return e;
  if (auto e = bind(rig, "displacement_inputs", m.displacement_inputs, names, displacement_))
    return e;
  if (auto e = bind(rig, "pressure_inputs", m.pressure_inputs, names, pressure_)) return e;
  if (auto e = bind(rig, "acceleration_inputs", m.acceleration_inputs, names, acceleration_))
    return e;
  if (auto e = bind_one(rig.source_file + ": backend.comedi.supply_pressure_input",
                        m.supply_pressure_input, supply_input_))
    return e;
  has_supply_output_ = m.supply_pressure_output.has_value();
  if (has_supply_output_) {
    const std::string where = rig.source_file + ": backend.comedi.supply_pressure_output";
    if (auto e = bind_one(where, *m.supply_pressure_output, supply_)) return e;
  }
  period_s_ = 1.0 / rig.fs_hz;
  reads_ = 0;
  do_hold_null();
  return std::nullopt;
}

void ComediBackend::do_release() {
  for (auto& [name, dev] : devices_) comedi_close(dev);
  devices_.clear();
  valves_.clear();
  displacement_.clear();
  pressure_.clear();
  acceleration_.clear();
  has_supply_output_ = false;
}

void ComediBackend::do_hold_null() noexcept {
  for (const Bound& b : valves_) write_output(b, 0.0);
}

IoStatus ComediBackend::do_read(SensorFrame& frame) {
  bool ok = true;
  for (std::size_t i = 0; i < valves_.size(); ++i) {
    ok = read_input(displacement_[i], frame.displacement_m[i]) && ok;
    ok = read_input(pressure_[i], frame.pressure_pa[i]) && ok;
    ok = read_input(acceleration_[i], frame.acceleration_g[i]) && ok;
  }
  ok = read_input(supply_input_, frame.supply_pressure_pa) && ok;
  frame.tick = reads_++;  // nominal time on the servo grid; the daemon's clock has the real one
  frame.time_s = static_cast<double>(frame.tick) * period_s_;
  return ok ? IoStatus::Ok : IoStatus::Error;
}

IoStatus ComediBackend::do_write(const std::array<double, kMaxActuators>& valve, int count) {
  bool ok = true;
  for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i) {
    ok =
        write_output(valves_[i], std::isfinite(valve[i]) ? std::clamp(valve[i], -1.0, 1.0) : 0.0) &&
        ok;
  }
  if (has_supply_output_) ok = write_output(supply_, supply_pressure_target()) && ok;
  return ok ? IoStatus::Ok : IoStatus::Error;
}

}  // namespace shake::hal
