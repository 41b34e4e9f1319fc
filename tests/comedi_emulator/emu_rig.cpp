#include "emu_rig.hpp"

#include <cmath>

namespace shake::emu {

RigLink::RigLink(const config::RigConfig& rig, Emulator& emu) : rig_(rig), emu_(emu) {
  plant_ = std::make_unique<plant::Plant>(rig_);
  const auto& m = rig_.backend.comedi;
  for (const auto& c : m.valve_outputs) valves_.push_back(pin(c));
  for (const auto& c : m.displacement_inputs) displacement_.push_back(pin(c));
  for (const auto& c : m.pressure_inputs) pressure_.push_back(pin(c));
  for (const auto& c : m.acceleration_inputs) acceleration_.push_back(pin(c));
  supply_in_ = pin(m.supply_pressure_input);
  if (m.supply_pressure_output) supply_out_ = pin(*m.supply_pressure_output);
  pump_ = line(m.digital.pump_enable);
  hp_ = line(m.digital.hp_solenoid);
  estop_ = line(m.digital.estop);
  pressure_ok_ = line(m.digital.pressure_ok);
  const auto n = static_cast<std::size_t>(plant_->actuator_count());
  command_.assign(n, 0.0);
  disp_.assign(n, 0.0);
  pres_.assign(n, 0.0);
  acc_.assign(n, 0.0);
  // The pins at power-up: valves at their null, the hydraulics off.
  for (const Pin& p : valves_) {
    if (p.sub != nullptr) p.sub->volts[static_cast<std::size_t>(p.channel)] = p.map.null_v;
  }
}

RigLink::Pin RigLink::pin(const config::ComediChannel& c) {
  Pin p;
  p.map = c;
  p.channel = c.channel;
  EmuDevice* d = emu_.find(c.device);
  if (d != nullptr && c.subdevice < static_cast<int>(d->board.subdevices.size())) {
    EmuSubdevice& s = d->board.subdevices[static_cast<std::size_t>(c.subdevice)];
    if (c.channel < s.n_channels) p.sub = &s;
  }
  return p;
}

RigLink::Line RigLink::line(const std::optional<config::ComediDigital>& d) {
  Line l;
  if (!d) return l;
  EmuDevice* dev = emu_.find(d->device);
  if (dev != nullptr && d->subdevice < static_cast<int>(dev->board.subdevices.size())) {
    l.sub = &dev->board.subdevices[static_cast<std::size_t>(d->subdevice)];
  }
  l.channel = d->channel;
  l.active_low = d->active_low;
  return l;
}

bool RigLink::asserted(const Line& l) {
  if (l.sub == nullptr) return false;
  const bool level = ((l.sub->bits >> l.channel) & 1u) != 0;
  return level != l.active_low;
}

void RigLink::set(const Line& l, bool on) {
  if (l.sub == nullptr) return;
  const bool level = on != l.active_low;
  const std::uint32_t bit = 1u << l.channel;
  l.sub->bits = level ? (l.sub->bits | bit) : (l.sub->bits & ~bit);
}

void RigLink::before_inputs_read() {
  if (dirty_) {
    step();
  } else if (!published_) {
    publish();
  }
  published_ = true;
}

void RigLink::before_scan() {
  step();
  published_ = true;
}

void RigLink::step() {
  {
    dirty_ = false;
    // What the servo amplifiers and the power unit see: the inverse of the channel map.
    const auto command_of = [](const Pin& p) {
      if (p.sub == nullptr) return 0.0;
      const double v = p.sub->volts[static_cast<std::size_t>(p.channel)];
      return (v - p.map.null_v) / (p.map.polarity * p.map.scale) - p.map.offset;
    };
    // The watchdog relay (watchdog_relay.hpp) holds the amplifiers' enable and the pump's
    // contactor: dropped, no valve current, and the pump stays off until its enable line has
    // been off once.
    const bool energised = emu_.relay().energised();
    if (!energised) pump_contactor_open_ = true;
    if (pump_contactor_open_ && pump_.sub != nullptr && !asserted(pump_)) {
      pump_contactor_open_ = !energised;
    }
    for (std::size_t i = 0; i < valves_.size() && i < command_.size(); ++i) {
      command_[i] = energised ? command_of(valves_[i]) : 0.0;
    }
    // The e-stop pressed at the last read stops the pump for this step.
    const bool estop = pressed_;
    double target = supply_out_.sub != nullptr ? command_of(supply_out_) : 0.0;
    // Wired interlock: no pump without its enable, or with the e-stop pressed; low pressure
    // only without the high-pressure solenoid.
    if ((pump_.sub != nullptr && !asserted(pump_)) || estop) target = 0.0;
    if (emu_.relay().configured() && pump_contactor_open_) target = 0.0;
    if (hp_.sub != nullptr && !asserted(hp_))
      target = std::min(target, rig_.hydraulics.low_pressure_pa);
    plant_->set_supply_target(std::max(target, 0.0));
    plant_->step(command_);
    const auto tick = static_cast<long>(plant_->tick());
    pressed_ = estop_at_ >= 0 && tick >= estop_at_ &&
               (estop_release_at_ < 0 || tick < estop_release_at_);
    publish();
  }
}

void RigLink::publish() {
  plant::SensorOutputs out{disp_, pres_, acc_, 0.0};
  plant_->sample(out);
  const auto put = [](const Pin& p, double value) {
    if (p.sub == nullptr) return;
    p.sub->volts[static_cast<std::size_t>(p.channel)] =
        (value - p.map.offset) / (p.map.polarity * p.map.scale);
  };
  for (std::size_t i = 0; i < disp_.size(); ++i) {
    if (i < displacement_.size()) put(displacement_[i], disp_[i]);
    if (i < pressure_.size()) put(pressure_[i], pres_[i]);
    if (i < acceleration_.size()) put(acceleration_[i], acc_[i]);
  }
  put(supply_in_, out.supply_pressure_pa);
  set(pressure_ok_, plant_->faults().supply_ok);
  set(estop_, pressed_ || plant_->faults().estop_active);
}

}  // namespace shake::emu
