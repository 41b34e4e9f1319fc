#include "daemon/station/fault_report.hpp"

#include <bit>
#include <cstdio>
#include <vector>

namespace shake::daemon {
namespace {

const char* sensor_name(int s) {
  static constexpr const char* kNames[] = {"displacement", "pressure", "acceleration"};
  return s >= 0 && s < 3 ? kNames[s] : nullptr;
}

using config::actuator_names;

std::string name_of(const std::vector<std::string>& names, int i) {
  return i >= 0 && i < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(i)] : "?";
}

/// The value in the unit a person reads it in, from the code and the evidence.
std::string amount(FaultCode code, int sensor, control::safety::Evidence evidence, double v) {
  char b[64];
  using F = FaultCode;
  if (evidence == control::safety::Evidence::Response) {
    std::snprintf(b, sizeof b, "slope %.2f", v);  // of the flow residual on the modelled flow
    return b;
  }
  const bool pressure = code == F::LimitPressure || code == F::LimitForceFight ||
                        code == F::SupplyLoss || sensor == 1;
  const bool acceleration = code == F::LimitAcceleration || sensor == 2;
  const bool length =
      code == F::StrokeLimit || code == F::LimitDisplacement || code == F::LimitSync || sensor == 0;
  if (pressure) {
    std::snprintf(b, sizeof b, "%.3g MPa", v / 1e6);
  } else if (acceleration) {
    std::snprintf(b, sizeof b, "%.3g g", v);
  } else if (length) {
    std::snprintf(b, sizeof b, "%.3g mm", v * 1e3);
  } else if (code == F::LimitVelocity || code == F::ValveStuck) {
    std::snprintf(b, sizeof b, "%.3g m/s", v);
  } else {
    std::snprintf(b, sizeof b, "%.4g", v);
  }
  return b;
}

}  // namespace

std::string describe_fault(const FaultRecord& f, const config::RigConfig& rig) {
  const auto& t = f.trip;
  const auto names = actuator_names(rig);
  std::string s = fault_name(t.code);
  if (t.actuator >= 0) s += " at " + name_of(names, t.actuator);
  if (t.dof >= 0 && t.table >= 0 && t.table < static_cast<int>(rig.tables.size())) {
    s += " of " + rig.tables[static_cast<std::size_t>(t.table)].name + " " +
         config::dof_name(static_cast<config::Dof>(t.dof));
  }
  if (std::popcount(t.candidates) > 1) {
    std::string group;
    for (int i = 0; i < 32; ++i)
      if ((t.candidates >> i) & 1u) group += (group.empty() ? "" : " ") + name_of(names, i);
    s += " (one of " + group + ")";
  }
  const char* sensor = sensor_name(t.sensor);
  const bool evidence = t.evidence != control::safety::Evidence::None;
  if (sensor != nullptr && evidence) {
    s += std::string(" (") + sensor + ", " + control::safety::evidence_name(t.evidence) + ")";
  } else if (sensor != nullptr || evidence) {
    s += std::string(" (") +
         (sensor != nullptr ? sensor : control::safety::evidence_name(t.evidence)) + ")";
  }
  if (t.limit != 0 || t.value != 0) {
    s += ": " + amount(t.code, t.sensor, t.evidence, t.value) + " against " +
         amount(t.code, t.sensor, t.evidence, t.limit);
  }
  s += std::string(", ") + config::trip_action_name(t.action);
  if (f.escalated_by != FaultCode::None)
    s += std::string(" (escalated by ") + fault_name(f.escalated_by) + ")";
  const auto ms = [&](std::int64_t tick) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f ms",
                  static_cast<double>(tick - static_cast<std::int64_t>(f.tick)) * 1e3 / rig.fs_hz);
    return std::string(b);
  };
  if (f.null_tick >= 0) s += "; valves null after " + ms(f.null_tick);
  if (f.rest_tick >= 0) s += ", at rest after " + ms(f.rest_tick);
  if (f.cause_present) s += "; the cause is still present";
  return s;
}

nlohmann::json fault_json(const FaultRecord& f, const config::RigConfig& rig) {
  using nlohmann::json;
  const auto& t = f.trip;
  const auto names = actuator_names(rig);
  const double ms_per_tick = 1e3 / rig.fs_hz;
  const auto since = [&](std::int64_t tick) {
    return tick < 0
               ? json(nullptr)
               : json(static_cast<double>(tick - static_cast<std::int64_t>(f.tick)) * ms_per_tick);
  };
  json candidates = json::array();
  for (int i = 0; i < 32; ++i)
    if ((t.candidates >> i) & 1u) candidates.push_back(name_of(names, i));
  const char* sensor = sensor_name(t.sensor);
  return {
      {"fault", fault_name(t.code)},
      {"action", config::trip_action_name(t.action)},
      {"evidence", control::safety::evidence_name(t.evidence)},
      {"sensor", sensor != nullptr ? json(sensor) : json(nullptr)},
      {"actuator", t.actuator >= 0 ? json(name_of(names, t.actuator)) : json(nullptr)},
      {"candidates", candidates},
      {"table", t.table >= 0 && t.table < static_cast<int>(rig.tables.size())
                    ? json(rig.tables[static_cast<std::size_t>(t.table)].name)
                    : json(nullptr)},
      {"dof", t.dof >= 0 ? json(config::dof_name(static_cast<config::Dof>(t.dof))) : json(nullptr)},
      {"value", t.value},
      {"limit", t.limit},
      {"tick", f.tick},
      {"time_s", f.time_s},
      {"null_ms", since(f.null_tick)},
      {"rest_ms", since(f.rest_tick)},
      {"escalated_by",
       f.escalated_by == FaultCode::None ? json(nullptr) : json(fault_name(f.escalated_by))},
      {"cause_present", f.cause_present}};
}

}  // namespace shake::daemon
