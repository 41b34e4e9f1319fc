#include "hal/comedi_probe.hpp"

#include <comedilib.h>

#include <cstdio>

#include "hal/comedi_backend.hpp"
#include "hal/comedi_startup_check.hpp"

namespace shake::hal {

namespace {

std::string format(const char* fmt, double a, double b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::string describe_device(const ComediBackend::DeviceReport& d) {
  const auto calibration = [&d](unsigned sub, int type) {
    const std::string c = d.calibration != nullptr ? d.calibration->describe(sub, type) : "";
    return c.empty() ? c : ", " + c;
  };
  std::string s = d.path + ": driver " + d.driver + ", board " + d.board + "\n";
  const int n = comedi_get_n_subdevices(d.handle);
  for (int i = 0; i < n; ++i) {
    const auto sub = static_cast<unsigned>(i);
    const int type = comedi_get_subdevice_type(d.handle, sub);
    if (type == COMEDI_SUBD_UNUSED) continue;
    const int channels = comedi_get_n_channels(d.handle, sub);
    const int flags = comedi_get_subdevice_flags(d.handle, sub);
    s += "  subdevice " + std::to_string(i) + ": " + subdevice_type_name(type) + ", " +
         std::to_string(channels) + " channels";
    if (flags >= 0 && (flags & SDF_SOFT_CALIBRATED) != 0) s += ", soft-calibrated";
    if (type == COMEDI_SUBD_AI || type == COMEDI_SUBD_AO) {
      s += ", " + std::to_string(comedi_get_maxdata(d.handle, sub, 0) + 1) + " steps, ranges";
      const int ranges = comedi_get_n_ranges(d.handle, sub, 0);
      for (int r = 0; r < ranges; ++r) {
        const comedi_range* rng = comedi_get_range(d.handle, sub, 0, static_cast<unsigned>(r));
        if (rng != nullptr)
          s += " " + std::to_string(r) + ":" + format("[%g, %g] V", rng->min, rng->max);
      }
    }
    s += calibration(sub, type) + "\n";
  }
  return s;
}

}  // namespace

std::optional<std::string> configure_and_read(ComediBackend& b, const config::RigConfig& rig,
                                              SensorFrame& frame) {
  if (auto err = b.configure(rig)) return err;
  if (b.read(frame) != IoStatus::Ok) return "reading the inputs failed: " + b.last_error();
  return std::nullopt;
}

ProbeResult probe_comedi(const config::RigConfig& rig) {
  ProbeResult result;
  if (rig.backend.kind != config::BackendKind::Comedi) {
    result.text = rig.source_file + ": backend.kind is not comedi: nothing to probe";
    return result;
  }
  ComediBackend b(true);
  SensorFrame frame;
  if (auto err = configure_and_read(b, rig, frame)) {
    result.text = *err;
    return result;
  }
  for (const auto& d : b.devices()) result.text += describe_device(d);
  result.text += "mapped channels (one reading of each input):\n";
  const auto readings = b.readings();
  const auto& channels = b.channels();
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const auto& c = channels[i];
    result.text += "  " + c.key + ": " + c.device + " subdevice " + std::to_string(c.subdevice) +
                   " channel " + std::to_string(c.channel) + " range " + std::to_string(c.range) +
                   format(" [%g, %g] V", c.range_min_v, c.range_max_v) + ", " +
                   cal_source_name(c.cal);
    if (!c.cal_file.empty() && c.cal != CalSource::Nominal) result.text += " " + c.cal_file;
    // Probing writes nothing, not even the caldacs: a run writes them at configure.
    if (c.cal == CalSource::Caldacs) result.text += " (not written by --probe)";
    if (!c.output) result.text += format(": %.4f V = %.6g", readings[i].volts, readings[i].value);
    result.text += "\n";
  }
  result.text += std::string("digital: estop ") + (frame.estop_active ? "pressed" : "released") +
                 ", pressure_ok " + (frame.supply_ok ? "closed" : "open") + "\n";
  result.text += "nothing was written to the boards\n";
  result.ok = true;
  return result;
}

}  // namespace shake::hal
