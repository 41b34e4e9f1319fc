#include <set>

#include "daemon/rt/preflight.hpp"
#include "daemon/rt/rt_report.hpp"

namespace shake::daemon::rt {

std::vector<std::string> comedi_devices(const config::RigConfig& rig) {
  if (rig.backend.kind != config::BackendKind::Comedi) return {};
  const auto& c = rig.backend.comedi;
  std::set<std::string> devices;
  for (const auto* list :
       {&c.valve_outputs, &c.displacement_inputs, &c.pressure_inputs, &c.acceleration_inputs}) {
    for (const auto& ch : *list) devices.insert(ch.device);
  }
  devices.insert(c.supply_pressure_input.device);
  for (const auto& d : c.devices) devices.insert(d.path);
  devices.erase("");
  return {devices.begin(), devices.end()};
}

PreflightInputs preflight_inputs(const config::RigConfig& rig) {
  PreflightInputs in;
  in.cpu = rig.realtime.cpu;
  in.priority = rig.realtime.priority;
  in.require = rig.realtime.require;
  in.fs_hz = rig.fs_hz;
  in.comedi_devices = comedi_devices(rig);
  return in;
}

void startup_checks(const PreflightInputs& in, const SystemFiles& sys, RtReport& report) {
  std::vector<PreflightCheck> checks{kernel_check(in, sys), cpu_check(in, sys)};
  for (auto& c : interrupt_checks(in, sys)) checks.push_back(std::move(c));
  checks.push_back(governor_check(in, sys));
  for (const auto& c : checks) {
    const std::string line =
        c.name + ": " + c.finding + (c.fix.empty() ? "" : " (fix: " + c.fix + ")");
    if (c.level == CheckLevel::Ok) report.granted.push_back(line);
    if (c.level == CheckLevel::Warning) report.warnings.push_back(line);
    if (c.level == CheckLevel::Refusal) report.fail(in.require, line);
  }
}

}  // namespace shake::daemon::rt
