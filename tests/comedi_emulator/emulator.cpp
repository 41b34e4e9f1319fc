#include "emulator.hpp"

#include <time.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "config/load.hpp"
#include "emu_rig.hpp"

namespace shake::emu {

Emulator& Emulator::instance() {
  static Emulator e;
  return e;
}

EmuDevice* Emulator::find(const std::string& path) {
  for (auto& d : devices_) {
    if (d->path == path) return d.get();
  }
  return nullptr;
}

void Emulator::ensure_started() {
  if (!started_) reset(nullptr);
}

void Emulator::reset(const char* faults) {
  started_ = true;
  for (auto& d : devices_) {  // their scan clocks take the mutex: let go of it meanwhile
    mutex_.unlock();
    stop_command(*d);
    mutex_.lock();
    if (d->command.read_fd >= 0) forget_command_fd(*d);
  }
  rig_.reset();
  devices_.clear();
  setup_error_.clear();
  estop_at_ = -1;
  cost_ = Cost{};
  const char* rig_path = std::getenv("SHAKE_EMU_RIG");
  if (rig_path == nullptr) {
    setup_error_ = "SHAKE_EMU_RIG is not set";
    return;
  }
  const config::LoadResult loaded = config::load_rig_config(rig_path);
  if (!loaded.ok()) {
    setup_error_ = std::string("SHAKE_EMU_RIG ") + rig_path + " does not load";
    return;
  }
  int unit = 0;
  for (const auto& e : loaded.rig->backend.comedi.devices) {
    auto d = std::make_unique<EmuDevice>();
    d->path = e.path;
    if (!make_board(e.board, unit++, d->board)) continue;  // not emulated: absent
    devices_.push_back(std::move(d));
  }
  if (const char* cost = std::getenv("SHAKE_EMU_COST")) {
    std::istringstream in(cost);
    std::string item;
    while (std::getline(in, item, ',')) {
      const auto eq = item.find('=');
      if (eq == std::string::npos) continue;
      const double v = std::atof(item.c_str() + eq + 1);
      if (item.compare(0, eq, "ioctl_us") == 0) cost_.ioctl_us = v;
      if (item.compare(0, eq, "chan_us") == 0) cost_.chan_us = v;
    }
  }
  scan_clock_ = ScanClock{};
  if (const char* clock = std::getenv("SHAKE_EMU_SCAN_CLOCK")) {
    const std::string c(clock);
    scan_clock_.wall = c.rfind("wall", 0) == 0;
    if (scan_clock_.wall && c.size() > 5 && c[4] == ':')
      scan_clock_.scale = std::atof(c.c_str() + 5);
    if (!(scan_clock_.scale > 0)) scan_clock_.scale = 1.0;
  }
  relay_.configure(nullptr, 0, 0);
  if (const auto& hb = loaded.rig->backend.comedi.digital.heartbeat) {
    EmuDevice* d = find(hb->device);
    if (d != nullptr && hb->subdevice < static_cast<int>(d->board.subdevices.size())) {
      relay_.configure(&d->board.subdevices[static_cast<std::size_t>(hb->subdevice)], hb->channel,
                       loaded.rig->backend.comedi.digital.heartbeat_relay_drop_ms);
    }
  }
  wire_loopbacks(loaded.rig->backend.comedi);
  const char* plant = std::getenv("SHAKE_EMU_PLANT");
  if (plant == nullptr || std::string(plant) != "0") {
    rig_ = std::make_unique<RigLink>(*loaded.rig, *this);
  }
  const char* spec = faults != nullptr ? faults : std::getenv("SHAKE_EMU_FAULTS");
  if (spec != nullptr) {
    std::istringstream in(spec);
    std::string item;
    while (std::getline(in, item, ';')) {
      if (!item.empty()) add_fault(item);
    }
  }
}

EmuSubdevice* Emulator::pin_subdevice(const std::string& device, int subdevice, int channel) {
  EmuDevice* d = find(device);
  if (d == nullptr || subdevice < 0 || subdevice >= static_cast<int>(d->board.subdevices.size()))
    return nullptr;
  EmuSubdevice& s = d->board.subdevices[static_cast<std::size_t>(subdevice)];
  return channel >= 0 && channel < s.n_channels ? &s : nullptr;
}

void Emulator::wire_loopbacks(const config::ComediBackendConfig& m) {
  loopback_inputs_.clear();
  for (const auto& l : m.loopback) {
    const bool valve = l.output_kind == config::ComediLoopback::Output::Valve;
    const auto k = static_cast<std::size_t>(l.valve);
    const config::ComediChannel* out =
        valve ? (k < m.valve_outputs.size() ? &m.valve_outputs[k] : nullptr)
              : (m.supply_pressure_output ? &*m.supply_pressure_output : nullptr);
    EmuSubdevice* to = pin_subdevice(l.input.device, l.input.subdevice, l.input.channel);
    EmuSubdevice* from =
        out != nullptr ? pin_subdevice(out->device, out->subdevice, out->channel) : nullptr;
    loopback_inputs_.push_back({to, static_cast<unsigned>(l.input.channel)});
    if (to == nullptr || from == nullptr || to->type != COMEDI_SUBD_AI) continue;
    to->wired.resize(static_cast<std::size_t>(to->n_channels));
    to->wired[static_cast<std::size_t>(l.input.channel)] = {from,
                                                            static_cast<unsigned>(out->channel)};
  }
}

void Emulator::add_fault(const std::string& item) {
  const auto eq = item.find('=');
  if (eq == std::string::npos) return;
  const std::string kind = item.substr(0, eq);
  const std::string arg = item.substr(eq + 1);
  if (kind == "missing") {
    if (EmuDevice* d = find(arg)) d->missing = true;
  } else if (kind == "board") {
    const auto colon = arg.rfind(':');
    if (EmuDevice* d = find(arg.substr(0, colon))) d->board.board = arg.substr(colon + 1);
  } else if (kind == "fail_ioctl" || kind == "fail_ioctl_sticky" || kind == "unplug_at") {
    const auto at = arg.find('@');
    if (EmuDevice* d = find(arg.substr(0, at))) {
      d->fail_from = static_cast<long>(d->insnlists) + std::atol(arg.c_str() + at + 1);
      d->fail_sticky = kind != "fail_ioctl";
      d->fail_errno = kind == "unplug_at" ? ENODEV : EIO;
    }
  } else if (kind == "etime_at") {
    const auto at = arg.find('@');
    if (EmuDevice* d = find(arg.substr(0, at))) {
      d->etime_at = static_cast<long>(d->insnlists) + std::atol(arg.c_str() + at + 1);
    }
  } else if (kind == "stuck") {
    // DEV:SUB:CHAN; the device path has no ':'
    const auto c2 = arg.rfind(':');
    const auto c1 = arg.rfind(':', c2 - 1);
    if (EmuDevice* d = find(arg.substr(0, c1))) {
      const auto sub = static_cast<std::size_t>(std::atoi(arg.c_str() + c1 + 1));
      const auto chan = static_cast<std::size_t>(std::atoi(arg.c_str() + c2 + 1));
      if (sub < d->board.subdevices.size() && chan < d->board.subdevices[sub].stuck.size()) {
        d->board.subdevices[sub].stuck[chan] = 1;
      }
    }
  } else if (kind == "scan_overrun_at" || kind == "scan_stall_at") {
    const auto at = arg.find('@');
    if (EmuDevice* d = find(arg.substr(0, at))) {
      (kind == "scan_overrun_at" ? d->command.overrun_at : d->command.stall_at) =
          std::atol(arg.c_str() + at + 1);
    }
  } else if (kind == "estop_at") {
    estop_at_ = std::atol(arg.c_str());
    if (rig_) rig_->set_estop_at(estop_at_);
  } else if (kind == "estop_release_at") {
    if (rig_) rig_->set_estop_release_at(std::atol(arg.c_str()));
  } else if (kind == "loopback_open") {
    // The K-th loopback's wire cut: its input floats (reads 0 V here).
    const auto k = static_cast<std::size_t>(std::atol(arg.c_str()));
    if (k < loopback_inputs_.size() && loopback_inputs_[k].sub != nullptr) {
      EmuSubdevice& to = *loopback_inputs_[k].sub;
      const unsigned c = loopback_inputs_[k].channel;
      if (c < to.wired.size()) to.wired[c] = {};
      to.volts[c] = 0.0;
    }
  } else if (kind == "clear_ioctl") {
    if (EmuDevice* d = find(arg)) {
      d->fail_from = -1;
      d->fail_sticky = false;
      d->failing = false;
      d->fail_errno = EIO;
      d->etime_at = -1;
    }
  }
}

void dump_pins(const EmuDevice& d) {
  const char* dir = std::getenv("SHAKE_EMU_DUMP");
  if (dir == nullptr) return;
  const std::string name = d.path.substr(d.path.rfind('/') + 1);
  std::ofstream out(std::string(dir) + "/" + name + ".pins");
  out << "writes " << d.writes << "\n";
  for (std::size_t s = 0; s < d.board.subdevices.size(); ++s) {
    const EmuSubdevice& sub = d.board.subdevices[s];
    if (sub.type == COMEDI_SUBD_AO) {
      for (std::size_t c = 0; c < sub.volts.size(); ++c) {
        out << "ao " << s << " " << c << " " << sub.volts[c] << "\n";
      }
    } else if (sub.type == COMEDI_SUBD_DIO) {
      out << "dio " << s << " " << sub.bits << "\n";
    }
  }
}

void spend(const Cost& c, unsigned channels) {
  const double us = c.ioctl_us + c.chan_us * channels;
  if (us <= 0) return;
  timespec t0{};
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (;;) {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    const double el = static_cast<double>(t.tv_sec - t0.tv_sec) * 1e6 +
                      static_cast<double>(t.tv_nsec - t0.tv_nsec) / 1e3;
    if (el >= us) return;
  }
}

}  // namespace shake::emu
