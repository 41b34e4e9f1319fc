#include "hal/comedi_backend.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "hal/comedi_startup_check.hpp"

namespace shake::hal {

namespace {

std::string located(const std::string& file, int line, const std::string& key) {
  return file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + key;
}

/// A number as the rig file would have it (no trailing zeros).
std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

/// Per device path, the subdevices `m` uses, in the order they first appear.
std::vector<std::pair<std::string, std::vector<unsigned>>> subdevices_used(
    const config::ComediBackendConfig& m) {
  std::vector<std::pair<std::string, std::vector<unsigned>>> plan;
  const auto add = [&plan](const std::string& device, int subdevice) {
    if (subdevice < 0) return;
    auto at =
        std::find_if(plan.begin(), plan.end(), [&](const auto& p) { return p.first == device; });
    if (at == plan.end()) at = plan.insert(plan.end(), {device, {}});
    const auto sub = static_cast<unsigned>(subdevice);
    if (std::find(at->second.begin(), at->second.end(), sub) == at->second.end()) {
      at->second.push_back(sub);
    }
  };
  for (const auto* list :
       {&m.valve_outputs, &m.displacement_inputs, &m.pressure_inputs, &m.acceleration_inputs}) {
    for (const auto& c : *list) add(c.device, c.subdevice);
  }
  add(m.supply_pressure_input.device, m.supply_pressure_input.subdevice);
  if (m.supply_pressure_output)
    add(m.supply_pressure_output->device, m.supply_pressure_output->subdevice);
  for (const auto& l : m.loopback) add(l.input.device, l.input.subdevice);
  for (const auto* d : {&m.digital.pump_enable, &m.digital.hp_solenoid, &m.digital.estop,
                        &m.digital.pressure_ok, &m.digital.heartbeat}) {
    if (*d) add((*d)->device, (*d)->subdevice);
  }
  return plan;
}

}  // namespace

ComediBackend::~ComediBackend() {
  do_release();
}

int ComediBackend::device_index(const std::string& path) {
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    if (devices_[i]->path() == path) return static_cast<int>(i);
  }
  // A device that cannot be opened is one problem, not one per channel.
  if (std::find(unopened_.begin(), unopened_.end(), path) != unopened_.end()) return -1;
  auto dev = std::make_unique<ComediDeviceIo>(path);
  auto err = dev->open();
  if (!err && !read_only_) err = lock_subdevices(*dev);  // before anything is written to it
  if (err) {
    dev->close();  // releases what was locked of it
    problems_.push_back(*err);
    unopened_.push_back(path);
    return -2;
  }
  // The calibration its entry names (never comedilib's default path: it carries the minor
  // number, so two identical boards whose minors swap would swap calibrations).
  const config::ComediDeviceExpect* entry = nullptr;
  int index = 0;
  for (const auto& e : expected_) {
    if (e.path == path) {
      entry = &e;
      break;
    }
    ++index;
  }
  BoardCalibration cal;
  // Another board than the entry expects is that entry's problem (check_device names it),
  // not its calibration's.
  if (entry == nullptr || check_device(dev->handle(), *entry).empty()) {
    load_calibration(*dev, entry, index, cal);
  }
  devices_.push_back(std::move(dev));
  calibrations_.push_back(std::move(cal));
  device_keys_.emplace_back();
  return static_cast<int>(devices_.size() - 1);
}

void ComediBackend::load_calibration(ComediDeviceIo& dev, const config::ComediDeviceExpect* entry,
                                     int index, BoardCalibration& cal) {
  const std::string& path = dev.path();
  auto err = BoardCalibration::load(dev.handle(), path, entry ? entry->calibration : "", cal);
  if (err && entry != nullptr) {
    const int line = entry->calibration_line > 0 ? entry->calibration_line : entry->line;
    problems_.push_back(located(file_, line,
                                "backend.comedi.devices[" + std::to_string(index) +
                                    "].calibration (" + path + ")") +
                        ": " + *err);
  } else if (err) {
    problems_.push_back(file_ + ": backend.comedi.devices: " + path +
                        " is not listed: list it, with its calibration (" + *err + ")");
  } else if (!read_only_ && cal.parsed() != nullptr && cal.need().caldac_subdevice >= 0) {
    // Held like the other subdevices used: comedi_calibrate cannot rewrite the caldacs of a
    // running rig.
    if (auto lock_err = lock_one(dev, static_cast<unsigned>(cal.need().caldac_subdevice))) {
      problems_.push_back(*lock_err);
    }
  }
}

std::optional<std::string> ComediBackend::lock_subdevices(ComediDeviceIo& dev) {
  // comedi_lock (comedi_fops.c, do_lock_ioctl): EBUSY when another file holds the subdevice
  // or runs a command on it; once this file holds it, another's instructions and commands on
  // it get EACCES, so that comedi_test, comedi_calibrate or a second daemon cannot write null
  // to the valves of a running rig. The kernel releases the locks when the file closes.
  for (const auto& [path, subdevices] : lock_plan_) {
    if (path != dev.path()) continue;
    for (const unsigned sub : subdevices) {
      if (auto err = lock_one(dev, sub)) return err;
    }
  }
  return std::nullopt;
}

std::optional<std::string> ComediBackend::lock_one(ComediDeviceIo& dev, unsigned sub) {
  if (comedi_lock(dev.handle(), sub) == 0) return std::nullopt;
  const int err = comedi_errno();
  std::string why =
      dev.path() + " subdevice " + std::to_string(sub) + ": comedi_lock: " + comedi_strerror(err);
  if (err == EBUSY || err == EACCES) {
    why +=
        " (another program holds it or runs an acquisition on it: another shaketabled, "
        "comedi_test, comedi_calibrate; stop it first, nothing was written to the board)";
  }
  return why;
}

bool ComediBackend::bind_analog(const std::string& key, const config::ComediChannel& c,
                                AnalogIn* in, AnalogOut* out, Conversion* checked) {
  const std::string where = located(file_, c.line, key);
  const int dev = device_index(c.device);
  if (dev < 0) {
    if (dev == -2) problems_.back() = where + ": " + problems_.back();
    return false;
  }
  ComediDeviceIo& io = *devices_[static_cast<std::size_t>(dev)];
  const auto sub = static_cast<unsigned>(c.subdevice);
  const auto chan = static_cast<unsigned>(c.channel);
  const auto range = static_cast<unsigned>(c.range);
  const ChannelKind kind = out != nullptr ? ChannelKind::AnalogOut : ChannelKind::AnalogIn;
  const auto mismatches = check_channel(io.handle(), sub, chan, range, kind, c.aref);
  for (const auto& m : mismatches) {
    problems_.push_back(where + ": " + channel_place(c.device, c.subdevice, c.channel) + ": " + m);
  }
  if (!mismatches.empty()) return false;
  note_use(where, dev, c.subdevice, c.channel, true, c.aref);
  Conversion conv;
  const auto direction = out != nullptr ? COMEDI_FROM_PHYSICAL : COMEDI_TO_PHYSICAL;
  const BoardCalibration& cal = calibrations_[static_cast<std::size_t>(dev)];
  auto err = make_conversion(io.handle(), sub, chan, range, direction, cal, conv);
  // The board's caldacs for this channel, before anything is written to it (--probe writes
  // nothing, so it only names them).
  if (!err && !read_only_) err = cal.apply(io.handle(), sub, chan, range, comedi_aref(c.aref));
  if (err) {
    problems_.push_back(where + ": " + channel_place(c.device, c.subdevice, c.channel) + " range " +
                        std::to_string(c.range) + ": " + *err);
    return false;
  }
  if (in == nullptr && out == nullptr) {
    *checked = conv;
    return true;
  }
  const unsigned chanspec = CR_PACK(chan, range, comedi_aref(c.aref));
  if (out != nullptr) {
    *out = AnalogOut{};
    out->device = dev;
    out->slot = io.add_analog_write(sub, chanspec);
    out->conv = conv;
    out->gain = c.polarity * c.scale;
    out->offset = c.offset;
    out->null_v = c.null_v;
  } else if (daq_) {
    *in = AnalogIn{};
    in->device = dev;
    in->scanned = true;
    in->slot = static_cast<int>(scan_entries_.size());
    scan_entries_.push_back({dev, sub, chanspec, key});
    in->report = static_cast<int>(reports_.size());
    in->conv = conv;
    in->gain = c.polarity * c.scale;
    in->offset = c.offset;
  } else {
    *in = AnalogIn{};
    in->device = dev;
    in->slot = io.add_analog_read(sub, chanspec);
    in->report = static_cast<int>(reports_.size());
    in->conv = conv;
    in->gain = c.polarity * c.scale;
    in->offset = c.offset;
  }
  std::string& keys = device_keys_[static_cast<std::size_t>(dev)];
  const std::string list = key.substr(0, key.find('['));
  if (keys.find(list) == std::string::npos) keys += (keys.empty() ? "" : ", ") + list;
  reports_.push_back({key, c.device, sub, chan, range, conv.range_min_v, conv.range_max_v,
                      conv.source, cal.file(), out != nullptr});
  return true;
}

void ComediBackend::note_use(const std::string& where, int dev, int subdevice, int channel,
                             bool analog, config::ComediAref aref) {
  comedi_t* h = devices_[static_cast<std::size_t>(dev)]->handle();
  const char* driver = comedi_get_driver_name(h);
  const char* board = comedi_get_board_name(h);
  uses_.push_back({where, devices_[static_cast<std::size_t>(dev)]->path(),
                   driver != nullptr ? driver : "", board != nullptr ? board : "", subdevice,
                   channel, analog, aref});
}

void ComediBackend::bind_inputs(const char* key, const std::vector<config::ComediChannel>& map,
                                const std::vector<std::string>& names, std::vector<AnalogIn>& out) {
  const std::string path = std::string("backend.comedi.") + key;
  if (map.size() != names.size()) {
    problems_.push_back(file_ + ": " + path + ": " + std::to_string(map.size()) + " channels for " +
                        std::to_string(names.size()) +
                        " actuators (one per actuator, in actuator order)");
    return;
  }
  out.assign(map.size(), AnalogIn{});
  for (std::size_t i = 0; i < map.size(); ++i) {
    bind_analog(path + "[" + std::to_string(i) + "] (" + names[i] + ")", map[i], &out[i], nullptr);
  }
}

void ComediBackend::bind_digital(const char* key, const std::optional<config::ComediDigital>& d,
                                 bool output, std::optional<Digital>& out) {
  out.reset();
  if (!d) return;
  const std::string where = located(file_, d->line, std::string("backend.comedi.digital.") + key);
  const int dev = device_index(d->device);
  if (dev < 0) {
    if (dev == -2) problems_.back() = where + ": " + problems_.back();
    return;
  }
  ComediDeviceIo& io = *devices_[static_cast<std::size_t>(dev)];
  const auto sub = static_cast<unsigned>(d->subdevice);
  const auto chan = static_cast<unsigned>(d->channel);
  const auto mismatches = check_channel(io.handle(), sub, chan, 0,
                                        output ? ChannelKind::DigitalOut : ChannelKind::DigitalIn);
  for (const auto& m : mismatches) {
    problems_.push_back(where + ": " + channel_place(d->device, d->subdevice, d->channel) + ": " +
                        m);
  }
  if (!mismatches.empty()) return;
  note_use(where, dev, d->subdevice, d->channel, false, config::ComediAref::Ground);
  // A DIO line is an input until configured; configuring is not part of the tick.
  if (!read_only_ && comedi_get_subdevice_type(io.handle(), sub) == COMEDI_SUBD_DIO &&
      comedi_dio_config(io.handle(), sub, chan, output ? COMEDI_OUTPUT : COMEDI_INPUT) < 0) {
    problems_.push_back(where + ": " + channel_place(d->device, d->subdevice, d->channel) +
                        ": comedi_dio_config: " + comedi_strerror(comedi_errno()));
    return;
  }
  const int slot = output ? io.digital_write_word(sub) : io.digital_read_word(sub);
  out = Digital{dev, slot, nullptr, chan, d->active_low};
  std::string& keys = device_keys_[static_cast<std::size_t>(dev)];
  keys += (keys.empty() ? "" : ", ") + std::string("digital.") + key;
}

void ComediBackend::resolve_pointers() {
  for (auto& d : devices_) d->finish();
  const auto in = [&](AnalogIn& a) {
    a.raw = a.scanned ? scan_->word(a.slot)
                      : devices_[static_cast<std::size_t>(a.device)]->read_data(a.slot);
  };
  const auto out = [&](AnalogOut& a) {
    a.raw = devices_[static_cast<std::size_t>(a.device)]->write_data(a.slot);
  };
  for (auto* list : {&displacement_, &pressure_, &acceleration_})
    std::for_each(list->begin(), list->end(), in);
  in(supply_in_);
  std::for_each(valves_.begin(), valves_.end(), out);
  if (supply_out_) out(*supply_out_);
  for (auto* d : {&estop_, &pressure_ok_}) {
    if (*d) (*d)->word = devices_[static_cast<std::size_t>((*d)->device)]->read_data((*d)->slot);
  }
  for (auto* d : {&pump_, &hp_solenoid_, &heartbeat_}) {
    if (!*d) continue;
    ComediDeviceIo& io = *devices_[static_cast<std::size_t>((*d)->device)];
    (*d)->word = io.write_data((*d)->slot);
    io.add_write_mask((*d)->slot, 1u << (*d)->bit);  // the lines this program drives
  }
}

void ComediBackend::setup_scan(const config::ComediBackendConfig& m) {
  const std::string where = located(file_, m.pacing_line, "backend.comedi.pacing");
  if (scan_entries_.empty()) {
    problems_.push_back(where + ": daq: no analogue input to scan");
    return;
  }
  const ScanEntry& first = scan_entries_.front();
  for (const ScanEntry& e : scan_entries_) {
    if (e.device == first.device && e.subdevice == first.subdevice) continue;
    const auto name = [&](const ScanEntry& x) {
      return devices_[static_cast<std::size_t>(x.device)]->path() + " subdevice " +
             std::to_string(x.subdevice) + " (" + x.key + ")";
    };
    problems_.push_back(where + ": daq scans one analogue-input subdevice, and the inputs are on " +
                        name(first) + " and " + name(e) +
                        ": put them on one board, or use pacing: software");
    return;
  }
  std::vector<unsigned> chanspecs;
  chanspecs.reserve(scan_entries_.size());
  for (const ScanEntry& e : scan_entries_) chanspecs.push_back(e.chanspec);
  ComediDeviceIo& io = *devices_[static_cast<std::size_t>(first.device)];
  scan_ = std::make_unique<ComediScan>();
  if (auto err = scan_->setup(io.handle(), io.path(), first.subdevice, chanspecs,
                              static_cast<std::int64_t>(std::llround(period_s_ * 1e9)),
                              m.convert_interval_ns)) {
    problems_.push_back(where + ": " + *err);
    scan_.reset();
    return;
  }
  scan_device_ = first.device;
}

std::optional<std::string> ComediBackend::do_configure(const config::RigConfig& rig,
                                                       std::vector<std::string>& names) {
  for (const auto& t : rig.tables) {
    for (const auto& a : t.actuators) names.push_back(a.name);
  }
  file_ = rig.source_file;
  problems_.clear();
  uses_.clear();
  unopened_.clear();
  const auto& m = rig.backend.comedi;
  lock_plan_ = subdevices_used(m);
  expected_ = m.devices;
  // --probe reads once by instructions: it starts no acquisition on the boards.
  daq_ = m.pacing == config::ComediPacing::Daq && !read_only_;
  period_s_ = 1.0 / rig.fs_hz;
  for (const auto& e : m.devices) {
    const int dev = device_index(e.path);
    const std::string where = located(file_, e.line, "backend.comedi.devices (" + e.path + ")");
    if (dev < 0) {
      if (dev == -2) problems_.back() = where + ": " + problems_.back();
      continue;
    }
    for (const auto& p : check_device(devices_[static_cast<std::size_t>(dev)]->handle(), e)) {
      problems_.push_back(where + ": " + p);
    }
    if (!e.pci_slot.empty()) {
      if (auto p = check_pci_slot(e.path, e.pci_slot, sysfs_root_)) {
        problems_.push_back(where + ": " + *p);
      }
    }
  }
  if (m.valve_outputs.size() != names.size()) {
    problems_.push_back(
        file_ + ": backend.comedi.valve_outputs: " + std::to_string(m.valve_outputs.size()) +
        " channels for " + std::to_string(names.size()) +
        " actuators (one per actuator, in actuator order)");
  } else {
    valves_.assign(names.size(), AnalogOut{});
    for (std::size_t i = 0; i < names.size(); ++i) {
      bind_analog("backend.comedi.valve_outputs[" + std::to_string(i) + "] (" + names[i] + ")",
                  m.valve_outputs[i], nullptr, &valves_[i]);
    }
  }
  bind_inputs("displacement_inputs", m.displacement_inputs, names, displacement_);
  bind_inputs("pressure_inputs", m.pressure_inputs, names, pressure_);
  bind_inputs("acceleration_inputs", m.acceleration_inputs, names, acceleration_);
  bind_analog("backend.comedi.supply_pressure_input", m.supply_pressure_input, &supply_in_,
              nullptr);
  if (m.supply_pressure_output) {
    supply_out_ =
        AnalogOut{};  // not emplace(): clang judges the nested type before the class is complete
    if (!bind_analog("backend.comedi.supply_pressure_output", *m.supply_pressure_output, nullptr,
                     &*supply_out_)) {
      supply_out_.reset();
    }
  }
  bind_loopbacks(m);
  bind_digital("estop", m.digital.estop, false, estop_);
  bind_digital("pressure_ok", m.digital.pressure_ok, false, pressure_ok_);
  bind_digital("pump_enable", m.digital.pump_enable, true, pump_);
  bind_digital("hp_solenoid", m.digital.hp_solenoid, true, hp_solenoid_);
  bind_digital("heartbeat", m.digital.heartbeat, true, heartbeat_);
  if (m.digital.heartbeat) {
    const double period_ms = 1e3 / rig.fs_hz;
    if (m.digital.heartbeat_relay_drop_ms < 10.0 * period_ms) {
      problems_.push_back(located(file_, m.digital.heartbeat->line,
                                  "backend.comedi.digital.heartbeat.relay_drop_ms") +
                          ": " + number(m.digital.heartbeat_relay_drop_ms) +
                          " ms is under 10 servo periods (" + number(10.0 * period_ms) +
                          " ms): a relay that drops within a few ticks trips on their jitter");
    }
  }
  for (auto& p : check_front_end(uses_)) problems_.push_back(std::move(p));
  if (daq_ && problems_.empty()) setup_scan(m);
  if (!problems_.empty()) {
    std::string all = "the Comedi boards do not match the config (" +
                      std::to_string(problems_.size()) + " problem" +
                      (problems_.size() == 1 ? "" : "s") + "):";
    for (const auto& p : problems_) all += "\n  " + p;
    return all;
  }
  resolve_pointers();
  low_pressure_pa_ = rig.hydraulics.low_pressure_pa;
  reads_ = 0;
  failed_device_.store(-1, std::memory_order_relaxed);
  failed_on_scan_.store(false, std::memory_order_relaxed);
  do_hold_null();
  scan_fresh_ = false;
  if (scan_) {
    if (auto err = scan_->start())
      return located(file_, m.pacing_line, "backend.comedi.pacing") + ": " + *err;
  }
  return std::nullopt;
}

std::optional<std::string> ComediBackend::do_activate() {
  if (read_only_) return std::string("activate: the backend was opened read-only (--probe)");
  if (scan_) {
    // A fresh acquisition: the buffer filled while Inactive and unread (configure to start
    // of the loop) must not overflow, nor its stale scans count as missed periods.
    scan_->cancel();
    scan_fresh_ = false;
    if (auto err = scan_->start()) return "activate: " + *err;
  }
  return std::nullopt;
}

void ComediBackend::do_release() {
  // Leave the boards safe before letting go of them (a close does not reset a DAC).
  if (!valves_.empty() && valves_.front().raw != nullptr) do_hold_null();
  if (scan_) scan_->cancel();  // before its device closes
  scan_.reset();
  scan_entries_.clear();
  scan_device_ = -1;
  calibrations_.clear();
  devices_.clear();
  device_keys_.clear();
  reports_.clear();
  valves_.clear();
  displacement_.clear();
  pressure_.clear();
  acceleration_.clear();
  supply_in_ = AnalogIn{};
  supply_out_.reset();
  estop_.reset();
  pressure_ok_.reset();
  pump_.reset();
  hp_solenoid_.reset();
  heartbeat_.reset();
  loopbacks_.clear();
  loopback_reports_.clear();
}

void ComediBackend::set_line(const std::optional<Digital>& d, bool on) noexcept {
  if (!d) return;
  const bool level = on != d->active_low;
  const lsampl_t bit = 1u << d->bit;
  d->word[1] = level ? (d->word[1] | bit) : (d->word[1] & ~bit);
}

void ComediBackend::set_outputs(const std::array<double, kMaxActuators>& valve, int count,
                                bool hydraulics, double supply_pa) noexcept {
  for (std::size_t i = 0; i < static_cast<std::size_t>(count) && i < valves_.size(); ++i) {
    const AnalogOut& o = valves_[i];
    const double u = std::isfinite(valve[i]) ? std::clamp(valve[i], -1.0, 1.0) : 0.0;
    *o.raw = volts_to_raw(o.conv, o.null_v + o.gain * (u + o.offset));
  }
  if (supply_out_) {
    const double pa = hydraulics && std::isfinite(supply_pa) ? std::max(supply_pa, 0.0) : 0.0;
    *supply_out_->raw = volts_to_raw(
        supply_out_->conv, supply_out_->null_v + supply_out_->gain * (pa + supply_out_->offset));
  }
  set_line(pump_, hydraulics && supply_pa > 0.0);
  set_line(hp_solenoid_, hydraulics && supply_pa > low_pressure_pa_ * 1.001);
}

void ComediBackend::note_failure(int device, bool write) noexcept {
  // The first failure is the one to explain (the safe-state write after it may fail too).
  if (failed_device_.load(std::memory_order_relaxed) >= 0) return;
  failed_errno_.store(devices_[static_cast<std::size_t>(device)]->last_errno(),
                      std::memory_order_relaxed);
  failed_on_write_.store(write, std::memory_order_relaxed);
  failed_device_.store(device, std::memory_order_release);
}

bool ComediBackend::write_devices() noexcept {
  bool ok = true;
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    if (!devices_[i]->has_writes()) continue;
    count_ioctls(1);
    if (!devices_[i]->write_all()) {
      ok = false;
      note_failure(static_cast<int>(i), true);
    }
  }
  return ok;
}

void ComediBackend::do_hold_null() noexcept {
  if (read_only_) return;
  if (valves_.empty() || valves_.front().raw == nullptr) return;
  static const std::array<double, kMaxActuators> kNull{};
  set_outputs(kNull, static_cast<int>(valves_.size()), false, 0.0);
  write_devices();
}

PeriodWait ComediBackend::do_wait_next_period() {
  if (!scan_) return {};
  const ComediScan::Wait w = scan_->wait();
  count_ioctls(w.calls);
  if (!w.ok) {
    if (failed_device_.load(std::memory_order_relaxed) < 0) {
      failed_on_scan_.store(true, std::memory_order_relaxed);
      failed_device_.store(scan_device_, std::memory_order_release);
    }
    return {false, true, false, 0};
  }
  scan_fresh_ = true;
  return {true, false, w.waited, w.skipped};
}

IoStatus ComediBackend::do_read(SensorFrame& frame) {
  // A caller that does not wait for the period (a test, a tool) takes the next scan here.
  if (scan_ && !scan_fresh_ && do_wait_next_period().failed) return IoStatus::Error;
  scan_fresh_ = false;
  bool ok = true;
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    if (!devices_[i]->has_reads()) continue;
    count_ioctls(1);
    if (!devices_[i]->read_all()) {
      ok = false;
      note_failure(static_cast<int>(i), false);
      break;
    }
  }
  if (!ok) return IoStatus::Error;
  const auto value = [](const AnalogIn& a) {
    return a.gain * raw_to_volts(a.conv, *a.raw) + a.offset;
  };
  for (std::size_t i = 0; i < displacement_.size(); ++i) {
    frame.displacement_m[i] = value(displacement_[i]);
    frame.pressure_pa[i] = value(pressure_[i]);
    frame.acceleration_g[i] = value(acceleration_[i]);
  }
  frame.supply_pressure_pa = value(supply_in_);
  const auto asserted = [](const Digital& d) {
    const bool level = ((d.word[1] >> d.bit) & 1u) != 0;
    return level != d.active_low;
  };
  frame.estop_active = estop_ ? asserted(*estop_) : false;
  frame.supply_ok = pressure_ok_ ? asserted(*pressure_ok_) : true;
  frame.tick = reads_++;  // nominal time on the servo grid; the daemon's clock has the real one
  frame.time_s = static_cast<double>(frame.tick) * period_s_;
  return IoStatus::Ok;
}

IoStatus ComediBackend::do_write(const std::array<double, kMaxActuators>& valve, int count) {
  if (read_only_) return IoStatus::Ok;
  // Pump and solenoid follow the station's supply target, in Error too (the station cuts it).
  set_outputs(valve, count, outputs_live(), supply_pressure_target());
  // The heartbeat changes level with every tick's write, and only there: a crashed, hung or
  // stalled servo loop stops it, and the external relay drops the amplifiers and the pump.
  heartbeat_level_ = !heartbeat_level_;
  set_line(heartbeat_, heartbeat_level_);
  return write_devices() ? IoStatus::Ok : IoStatus::Error;
}

std::vector<ComediBackend::Reading> ComediBackend::readings() const {
  std::vector<Reading> out(reports_.size(), Reading{__builtin_nan(""), __builtin_nan("")});
  const auto put = [&](const AnalogIn& a) {
    if (a.report < 0 || a.raw == nullptr) return;
    const double v = raw_to_volts(a.conv, *a.raw);
    out[static_cast<std::size_t>(a.report)] = {v, a.gain * v + a.offset};
  };
  for (const auto* list : {&displacement_, &pressure_, &acceleration_}) {
    std::for_each(list->begin(), list->end(), put);
  }
  put(supply_in_);
  return out;
}

std::vector<ComediBackend::DeviceReport> ComediBackend::devices() const {
  std::vector<DeviceReport> out;
  for (std::size_t i = 0; i < devices_.size(); ++i) {
    const auto& d = devices_[i];
    const char* driver = comedi_get_driver_name(d->handle());
    const char* board = comedi_get_board_name(d->handle());
    out.push_back({d->path(), driver != nullptr ? driver : "?", board != nullptr ? board : "?",
                   d->handle(), &calibrations_[i]});
  }
  return out;
}

std::string ComediBackend::describe_rt_failure() const {
  const int i = failed_device_.load(std::memory_order_acquire);
  if (i < 0 || static_cast<std::size_t>(i) >= devices_.size()) return {};
  const ComediDeviceIo& d = *devices_[static_cast<std::size_t>(i)];
  if (failed_on_scan_.load(std::memory_order_relaxed) && scan_) {
    return scan_->describe() + " (" + file_ + ": backend.comedi.pacing, " +
           device_keys_[static_cast<std::size_t>(i)] + ")";
  }
  const char* driver = comedi_get_driver_name(d.handle());
  const char* board = comedi_get_board_name(d.handle());
  const bool write = failed_on_write_.load(std::memory_order_relaxed);
  return d.path() + " (" + (driver != nullptr ? driver : "?") + " " +
         (board != nullptr ? board : "?") + "): comedi_do_insnlist of its " +
         std::to_string(write ? d.write_count() : d.read_count()) +
         (write ? " outputs" : " inputs") + " (" + file_ + ": " +
         device_keys_[static_cast<std::size_t>(i)] +
         "): " + comedi_strerror(failed_errno_.load(std::memory_order_relaxed));
}

}  // namespace shake::hal
