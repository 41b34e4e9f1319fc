// ComediBackend's commissioning loopbacks (backend.comedi.loopback): a mapped output wired to
// a spare input, written and read back by instructions outside any servo loop
// (comedi_loopback.hpp says what the check is for).
#include <chrono>
#include <cmath>
#include <thread>

#include "hal/comedi_backend.hpp"
#include "hal/comedi_startup_check.hpp"

namespace shake::hal {

void ComediBackend::bind_loopbacks(const config::ComediBackendConfig& m) {
  loopbacks_.clear();
  loopback_reports_.clear();
  for (std::size_t i = 0; i < m.loopback.size(); ++i) {
    const config::ComediLoopback& l = m.loopback[i];
    const std::string key = "backend.comedi.loopback[" + std::to_string(i) + "]";
    const bool valve = l.output_kind == config::ComediLoopback::Output::Valve;
    const auto k = static_cast<std::size_t>(l.valve);
    // The config reader checked the name; the output itself was bound (or its problem listed).
    const AnalogOut* bound = valve ? (k < valves_.size() ? &valves_[k] : nullptr)
                                   : (supply_out_ ? &*supply_out_ : nullptr);
    const config::ComediChannel* oc =
        valve ? (k < m.valve_outputs.size() ? &m.valve_outputs[k] : nullptr)
              : (m.supply_pressure_output ? &*m.supply_pressure_output : nullptr);
    Loopback lb;
    if (!bind_analog(key + ".input", l.input, nullptr, nullptr, &lb.in_conv)) continue;
    if (bound == nullptr || oc == nullptr || bound->conv.maxdata == 0) continue;
    lb.out_device = bound->device;
    lb.out_sub = static_cast<unsigned>(oc->subdevice);
    lb.out_chanspec = CR_PACK(static_cast<unsigned>(oc->channel), static_cast<unsigned>(oc->range),
                              comedi_aref(oc->aref));
    lb.out_conv = bound->conv;
    lb.in_device = device_index(l.input.device);
    lb.in_sub = static_cast<unsigned>(l.input.subdevice);
    lb.in_chanspec = CR_PACK(static_cast<unsigned>(l.input.channel),
                             static_cast<unsigned>(l.input.range), comedi_aref(l.input.aref));
    LoopbackReport r;
    r.key = key;
    r.output_key = valve ? "backend.comedi.valve_outputs[" + std::to_string(k) + "]"
                         : std::string("backend.comedi.supply_pressure_output");
    for (const auto& rep : reports_) {
      if (rep.output && rep.key.rfind(r.output_key, 0) == 0) r.output_key = rep.key;  // + name
    }
    r.input_place = channel_place(l.input.device, l.input.subdevice, l.input.channel);
    r.out_min_v = lb.out_conv.range_min_v;
    r.out_max_v = lb.out_conv.range_max_v;
    r.in_min_v = lb.in_conv.range_min_v;
    r.in_max_v = lb.in_conv.range_max_v;
    // The safe state's volts, as set_outputs writes them (null command, no pressure).
    r.null_v = bound->null_v + bound->gain * bound->offset;
    r.tolerance_v = l.tolerance_v;
    loopbacks_.push_back(lb);
    loopback_reports_.push_back(r);
  }
}

std::optional<std::string> ComediBackend::loopback_measure(std::size_t i, double volts,
                                                           int samples, double& mean_v) {
  if (i >= loopbacks_.size()) return std::string("no loopback ") + std::to_string(i);
  if (read_only_) return std::string("the backend was opened read-only (--probe)");
  if (state() != State::Inactive) {
    return std::string("a loopback is measured with the backend Inactive, not ") +
           state_name(state());
  }
  if (scan_) return std::string("a loopback is measured with pacing: software");
  const Loopback& l = loopbacks_[i];
  comedi_t* out = devices_[static_cast<std::size_t>(l.out_device)]->handle();
  comedi_t* in = devices_[static_cast<std::size_t>(l.in_device)]->handle();
  const auto failed = [&](const char* what) {
    const std::string why = std::string(what) + ": " + comedi_strerror(comedi_errno());
    do_hold_null();
    return why;
  };
  if (comedi_data_write(out, l.out_sub, CR_CHAN(l.out_chanspec), CR_RANGE(l.out_chanspec),
                        CR_AREF(l.out_chanspec), volts_to_raw(l.out_conv, volts)) < 0) {
    return failed("comedi_data_write of the output");
  }
  // An output settles in microseconds; the wait covers a slow input filter on the wire.
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  double sum = 0;
  for (int k = 0; k < samples; ++k) {
    lsampl_t raw = 0;
    if (comedi_data_read(in, l.in_sub, CR_CHAN(l.in_chanspec), CR_RANGE(l.in_chanspec),
                         CR_AREF(l.in_chanspec), &raw) < 0) {
      return failed("comedi_data_read of the input");
    }
    sum += raw_to_volts(l.in_conv, raw);
  }
  mean_v = sum / std::max(samples, 1);
  do_hold_null();
  return std::nullopt;
}

}  // namespace shake::hal
