// backend.comedi of the rig YAML: the channel map, the interlock lines and the devices the
// start-up check expects (schema in docs/configuration.md, `backend`).
#include "config/comedi_read.hpp"

#include <cctype>

#include "config/read_sections.hpp"

namespace shake::config {
namespace {

int line_of(const MapReader& m) {
  const YAML::Mark mark = m.node().Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

void read_aref(MapReader& c, ComediAref& aref) {
  c.choice("aref", aref,
           {{"ground", ComediAref::Ground},
            {"common", ComediAref::Common},
            {"differential", ComediAref::Differential},
            {"other", ComediAref::Other}},
           kOpt);
}

void read_channel(MapReader& c, ComediChannel& ch, bool output) {
  c.string("device", ch.device);
  c.integer("subdevice", ch.subdevice, 0, 64);
  c.integer("channel", ch.channel, 0, 1023);
  c.integer("range", ch.range, 0, 64, kOpt);
  read_aref(c, ch.aref);
  c.choice("polarity", ch.polarity, {{"normal", 1.0}, {"inverted", -1.0}}, kOpt);
  c.number("scale", ch.scale, any_finite());
  c.number("offset", ch.offset, any_finite(), kOpt);
  // An input has no null voltage: reading one there would be a mistake silently ignored.
  if (output) c.number("null_v", ch.null_v, in(-10.0, 10.0), kOpt);
  if (ch.scale == 0.0)
    c.context().error(c.node()["scale"].Mark(), c.path_of("scale"), "must not be 0");
  ch.line = line_of(c);
}

void read_list(MapReader& m, const char* key, std::vector<ComediChannel>& out, bool output) {
  for_each_item(m, key, kReq, [&](MapReader& c, int) {
    ComediChannel ch;
    read_channel(c, ch, output);
    out.push_back(ch);
  });
}

void read_single(MapReader& m, const char* key, Need need, std::optional<ComediChannel>& out,
                 bool output) {
  with_section(m, key, need, [&](MapReader& s) {
    ComediChannel ch;
    read_channel(s, ch, output);
    out = ch;
  });
}

void read_line(MapReader& s, bool default_active_low, std::optional<ComediDigital>& out) {
  ComediDigital d;
  d.active_low = default_active_low;
  s.string("device", d.device);
  s.integer("subdevice", d.subdevice, 0, 64);
  s.integer("channel", d.channel, 0, 31);  // one INSN_BITS word per subdevice
  s.boolean("active_low", d.active_low, kOpt);
  d.line = line_of(s);
  out = d;
}

void read_digital(MapReader& m, const char* key, bool default_active_low,
                  std::optional<ComediDigital>& out, Need need = kOpt) {
  with_section(m, key, need, [&](MapReader& s) { read_line(s, default_active_low, out); });
}

/// "0000:03:00.0": 4 hex digits, 2, 2 and one digit 0-7 (sysfs's name of a PCI function).
bool is_pci_address(const std::string& a) {
  if (a.size() != 12 || a[4] != ':' || a[7] != ':' || a[10] != '.') return false;
  for (const std::size_t i : {0U, 1U, 2U, 3U, 5U, 6U, 8U, 9U}) {
    if (std::isxdigit(static_cast<unsigned char>(a[i])) == 0) return false;
  }
  return a[11] >= '0' && a[11] <= '7';
}

void read_loopback(MapReader& m, ComediBackendConfig& b) {
  for_each_item(m, "loopback", kOpt, [&](MapReader& l, int) {
    ComediLoopback lb;
    l.string("output", lb.output);  // resolved against the actuators by validate_rig
    // A spare input: only its place; it reads volts, so it has no scale.
    with_section(l, "input", kReq, [&](MapReader& pin) {
      pin.string("device", lb.input.device);
      pin.integer("subdevice", lb.input.subdevice, 0, 64);
      pin.integer("channel", lb.input.channel, 0, 1023);
      pin.integer("range", lb.input.range, 0, 64, kOpt);
      read_aref(pin, lb.input.aref);
      lb.input.line = line_of(pin);
    });
    l.number("tolerance_v", lb.tolerance_v, in(1e-4, 1.0), kOpt);
    lb.line = line_of(l);
    b.loopback.push_back(lb);
  });
}

}  // namespace

void read_comedi_backend(MapReader& c, ComediBackendConfig& b) {
  if (c.choice("pacing", b.pacing,
               {{"software", ComediPacing::Software}, {"daq", ComediPacing::Daq}}, kOpt)) {
    const YAML::Mark mark = c.node()["pacing"].Mark();
    b.pacing_line = mark.line >= 0 ? mark.line + 1 : 0;
  }
  c.integer("convert_interval_ns", b.convert_interval_ns, 0, 1000000, kOpt);
  for_each_item(c, "devices", kOpt, [&](MapReader& d, int) {
    ComediDeviceExpect e;
    d.string("path", e.path);
    d.string("driver", e.driver, kOpt);
    d.string("board", e.board, kOpt);
    if (d.string("pci_slot", e.pci_slot, kOpt) && !is_pci_address(e.pci_slot)) {
      d.context().error(d.node()["pci_slot"].Mark(), d.path_of("pci_slot"),
                        "'" + e.pci_slot +
                            "' is not a PCI address (domain:bus:device.function, e.g. "
                            "0000:03:00.0, as lspci -D prints it)");
    }
    if (d.string("calibration", e.calibration, kOpt)) {
      const YAML::Mark mark = d.node()["calibration"].Mark();
      e.calibration_line = mark.line >= 0 ? mark.line + 1 : 0;
      if (e.calibration != "none" && e.calibration.front() != '/') {
        // Beside the rig file, wherever the daemon was started from.
        const std::string& file = d.context().file();
        const auto slash = file.rfind('/');
        if (slash != std::string::npos) e.calibration = file.substr(0, slash + 1) + e.calibration;
      }
    }
    e.line = line_of(d);
    b.devices.push_back(e);
  });
  read_list(c, "valve_outputs", b.valve_outputs, true);
  read_list(c, "displacement_inputs", b.displacement_inputs, false);
  read_list(c, "pressure_inputs", b.pressure_inputs, false);
  read_list(c, "acceleration_inputs", b.acceleration_inputs, false);
  // Required: without it no supply loss could latch and `hydraulics on` could not see
  // whether the pressure came up.
  std::optional<ComediChannel> supply_in;
  read_single(c, "supply_pressure_input", kReq, supply_in, false);
  if (supply_in) b.supply_pressure_input = *supply_in;
  read_single(c, "supply_pressure_output", kOpt, b.supply_pressure_output, true);
  // Required, as the e-stop within it: a real rig's controller that cannot see the e-stop
  // chain would drive on through a pressed mushroom or a cut wire.
  with_section(c, "digital", kReq, [&](MapReader& d) {
    read_digital(d, "pump_enable", false, b.digital.pump_enable);
    read_digital(d, "hp_solenoid", false, b.digital.hp_solenoid);
    // Wired fail-safe (normally closed, active low): a cut wire reads as pressed.
    read_digital(d, "estop", true, b.digital.estop, kReq);
    read_digital(d, "pressure_ok", false, b.digital.pressure_ok);
    // The watchdog relay's charge pump, and the relay's drop-out time (at least 10 servo
    // periods, checked at configure: a relay that drops within a few ticks trips on jitter).
    with_section(d, "heartbeat", kOpt, [&](MapReader& s) {
      read_line(s, false, b.digital.heartbeat);
      s.number("relay_drop_ms", b.digital.heartbeat_relay_drop_ms, in(1.0, 10000.0));
    });
  });
  read_loopback(c, b);
}

}  // namespace shake::config
