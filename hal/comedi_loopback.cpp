#include "hal/comedi_loopback.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hal/comedi_backend.hpp"
#include "hal/comedi_probe.hpp"

namespace shake::hal {

namespace {

constexpr int kSamples = 16;  ///< readings averaged per point (the input's noise)

std::string volts(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.4f V", v);
  return buf;
}

/// Why writing valve voltages now could move the table, or "". (The pump-enable line is
/// held off by the backend; the supply transducer says whether the oil still holds pressure.)
std::string pressure_present(const config::RigConfig& rig, const SensorFrame& frame) {
  const double limit = 0.1 * rig.hydraulics.low_pressure_pa;
  if (!(std::abs(frame.supply_pressure_pa) <= limit)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the supply reads %.3g MPa (over %.3g MPa, a tenth of the low stage)",
                  frame.supply_pressure_pa / 1e6, limit / 1e6);
    return buf;
  }
  return "";
}

}  // namespace

std::vector<double> loopback_test_volts(double lo_v, double hi_v, double null_v) {
  const double span = hi_v - lo_v;
  return {lo_v + 0.05 * span, lo_v + 0.275 * span, std::clamp(null_v, lo_v, hi_v),
          lo_v + 0.725 * span, lo_v + 0.95 * span};
}

LoopbackResult run_loopback(const config::RigConfig& rig_in, const std::string& sysfs_root) {
  LoopbackResult result;
  if (rig_in.backend.kind != config::BackendKind::Comedi) {
    result.text = rig_in.source_file + ": backend.kind is not comedi: no loopback to test";
    return result;
  }
  if (rig_in.backend.comedi.loopback.empty()) {
    result.text = rig_in.source_file +
                  ": backend.comedi.loopback is empty: list each output the lab wired back to a "
                  "spare input (docs/commissioning.md, \"Loopback\")";
    return result;
  }
  config::RigConfig rig = rig_in;
  rig.backend.comedi.pacing = config::ComediPacing::Software;  // instructions only
  ComediBackend b;
  b.set_sysfs_root(sysfs_root);
  SensorFrame frame;
  if (auto err = configure_and_read(b, rig, frame)) {
    result.text = *err;
    return result;
  }
  if (const std::string why = pressure_present(rig, frame); !why.empty()) {
    result.text = "loopback refused, nothing written: " + why +
                  "; the outputs are valve commands: stop the pump first";
    return result;
  }
  result.ok = true;
  for (std::size_t i = 0; i < b.loopbacks().size(); ++i) {
    const auto& r = b.loopbacks()[i];
    LoopbackPair pair{r.key, r.output_key, r.input_place, r.tolerance_v, {}, true};
    const double lo = std::max(r.out_min_v, r.in_min_v);
    const double hi = std::min(r.out_max_v, r.in_max_v);
    result.text += r.key + ": " + r.output_key + " -> " + r.input_place + " (tolerance " +
                   volts(r.tolerance_v) + ")\n";
    if (!(hi > lo)) {
      pair.ok = false;
      result.text += "  the output's and the input's ranges do not overlap\n";
    }
    for (const double v : hi > lo ? loopback_test_volts(lo, hi, r.null_v) : std::vector<double>{}) {
      LoopbackPoint p{v, 0, false};
      if (auto err = b.loopback_measure(i, v, kSamples, p.read_v)) {
        result.text += "  " + volts(v) + ": " + *err + "\n";
        pair.ok = false;
        pair.points.push_back(p);
        break;
      }
      const double error = p.read_v - v;
      p.ok = std::abs(error) <= r.tolerance_v;  // NaN (saturated input) fails
      pair.ok = pair.ok && p.ok;
      result.text += "  wrote " + volts(v) + ", read " +
                     (std::isnan(p.read_v) ? std::string("saturated (either end of the input)")
                                           : volts(p.read_v) + ", error " + volts(error)) +
                     (p.ok ? "  ok\n" : "  FAIL\n");
      pair.points.push_back(p);
    }
    result.ok = result.ok && pair.ok;
    result.pairs.push_back(std::move(pair));
  }
  result.text += std::string("loopback: ") + (result.ok ? "every point within its tolerance"
                                                        : "FAILED (see the points above)") +
                 "; every output is back in its safe state\n";
  return result;
}

}  // namespace shake::hal
