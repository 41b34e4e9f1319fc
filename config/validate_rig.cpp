#include "config/validate_rig.hpp"

#include <Eigen/Dense>
#include <array>
#include <utility>
#include <cmath>
#include <map>
#include <string>

#include "config/did_you_mean.hpp"
#include "config/stroke_check.hpp"
#include "config/validate_safety.hpp"
#include "config/yaml_marks.hpp"

namespace shake::config {
namespace {

void check_unique_names(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  std::map<std::string, std::string> tables;
  std::map<std::string, std::string> actuators;
  for (int t = 0; t < static_cast<int>(rig.tables.size()); ++t) {
    const auto& table = rig.tables[static_cast<std::size_t>(t)];
    const std::string tpath = indexed("tables", t);
    if (!tables.emplace(table.name, tpath).second) {
      ctx.error(mark_at(top, {"tables", t, "name"}), tpath + ".name",
                "duplicate table name '" + table.name + "' (also " + tables[table.name] + ")");
    }
    for (int a = 0; a < static_cast<int>(table.actuators.size()); ++a) {
      const auto& act = table.actuators[static_cast<std::size_t>(a)];
      const std::string apath = indexed(tpath + ".actuators", a);
      if (!actuators.emplace(act.name, apath).second) {
        ctx.error(mark_at(top, {"tables", t, "actuators", a, "name"}), apath + ".name",
                  "duplicate actuator name '" + act.name + "' (also " + actuators[act.name] + ")");
      }
    }
  }
}

void check_geometry(const YAML::Node& top, RigConfig& rig, YamlContext& ctx) {
  for (int t = 0; t < static_cast<int>(rig.tables.size()); ++t) {
    auto& table = rig.tables[static_cast<std::size_t>(t)];
    const std::string tpath = indexed("tables", t);
    if (table.actuators.size() < 6) {
      ctx.error(mark_at(top, {"tables", t, "actuators"}), tpath + ".actuators",
                "a 6-DOF table needs at least 6 actuators, got " +
                    std::to_string(table.actuators.size()));
      continue;
    }
    if (table.actuators.size() > kMaxTableActuators) {
      ctx.error(mark_at(top, {"tables", t, "actuators"}), tpath + ".actuators",
                "at most " + std::to_string(kMaxTableActuators) +
                    " actuators per table are supported, got " +
                    std::to_string(table.actuators.size()));
      continue;
    }
    Eigen::MatrixXd jacobian(static_cast<Eigen::Index>(table.actuators.size()), 6);
    bool directions_ok = true;
    for (int a = 0; a < static_cast<int>(table.actuators.size()); ++a) {
      auto& act = table.actuators[static_cast<std::size_t>(a)];
      Eigen::Vector3d d(act.direction[0], act.direction[1], act.direction[2]);
      if (d.norm() < 1e-6) {
        ctx.error(mark_at(top, {"tables", t, "actuators", a, "direction"}),
                  indexed(tpath + ".actuators", a) + ".direction", "must not be the zero vector");
        directions_ok = false;
        continue;
      }
      d.normalize();
      act.direction = {d.x(), d.y(), d.z()};
      const Eigen::Vector3d p(act.position_m[0], act.position_m[1], act.position_m[2]);
      jacobian.row(a) << d.transpose(), p.cross(d).transpose();
    }
    if (!directions_ok) continue;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(jacobian);
    const auto& sv = svd.singularValues();
    if (sv(5) < 1e-6 * sv(0)) {
      ctx.error(mark_at(top, {"tables", t, "actuators"}), tpath + ".actuators",
                "actuator geometry does not span all 6 DOF (Jacobian rank < 6): check "
                "position_m and direction");
    }
  }
}

void check_channels(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  std::map<std::string, int> seen;
  std::map<std::pair<int, int>, std::string> dofs;
  for (int c = 0; c < static_cast<int>(rig.channels.size()); ++c) {
    const auto& ch = rig.channels[static_cast<std::size_t>(c)];
    const std::string cpath = indexed("channels", c);
    if (!seen.emplace(ch.name, c).second) {
      ctx.error(mark_at(top, {"channels", c, "name"}), cpath + ".name",
                "duplicate channel name '" + ch.name + "'");
    }
    if (ch.table >= static_cast<int>(rig.tables.size())) {
      ctx.error(mark_at(top, {"channels", c, "table"}), cpath + ".table",
                "table index " + std::to_string(ch.table) + " out of range: the rig has " +
                    std::to_string(rig.tables.size()) + " table(s), indices from 0");
      continue;
    }
    const auto key = std::make_pair(ch.table, static_cast<int>(ch.dof));
    if (!dofs.emplace(key, ch.name).second) {
      ctx.error(mark_at(top, {"channels", c, "dof"}), cpath + ".dof",
                "channel '" + ch.name + "' controls the same table DOF as '" + dofs[key] + "'");
    }
  }
}

void check_faults(const YAML::Node& top, RigConfig& rig, YamlContext& ctx) {
  std::vector<std::string> names;
  for (const auto& t : rig.tables)
    for (const auto& a : t.actuators) names.push_back(a.name);
  auto& faults = rig.backend.sim.faults;
  for (int f = 0; f < static_cast<int>(faults.size()); ++f) {
    auto& e = faults[static_cast<std::size_t>(f)];
    if (e.kind != FaultKind::SensorDropout && e.kind != FaultKind::SensorBias &&
        e.kind != FaultKind::ValveStuck) {
      continue;
    }
    e.actuator_index = rig.actuator_index(e.actuator);
    if (e.actuator_index < 0) {
      std::string message = "no actuator named '" + e.actuator + "'";
      const std::string guess = closest_match(e.actuator, names);
      if (!guess.empty()) message += "; did you mean '" + guess + "'?";
      ctx.error(mark_at(top, {"backend", "sim", "faults", f, "actuator"}),
                indexed("backend.sim.faults", f) + ".actuator", message);
    }
  }
}

/// Each loopback's `output`: an actuator (its valve output) or `supply_pressure`.
void resolve_loopbacks(const YAML::Node& top, RigConfig& rig, YamlContext& ctx) {
  auto& loopbacks = rig.backend.comedi.loopback;
  for (int i = 0; i < static_cast<int>(loopbacks.size()); ++i) {
    ComediLoopback& l = loopbacks[static_cast<std::size_t>(i)];
    const auto error = [&](const std::string& message) {
      ctx.error(mark_at(top, {"backend", "comedi", "loopback", i, "output"}),
                indexed("backend.comedi.loopback", i) + ".output", message);
    };
    if (l.output == "supply_pressure") {
      l.output_kind = ComediLoopback::Output::SupplyPressure;
      if (!rig.backend.comedi.supply_pressure_output) {
        error("supply_pressure: backend.comedi.supply_pressure_output is not configured");
      }
      continue;
    }
    l.output_kind = ComediLoopback::Output::Valve;
    l.valve = rig.actuator_index(l.output);
    if (l.valve < 0) {
      const auto names = actuator_names(rig);
      std::string message = "'" + l.output +
                            "' is neither an actuator (its valve output) nor supply_pressure";
      const std::string guess = closest_match(l.output, names);
      if (!guess.empty()) message += "; did you mean '" + guess + "'?";
      error(message);
    }
  }
}

void check_comedi(const YAML::Node& top, RigConfig& rig, YamlContext& ctx) {
  if (rig.backend.kind != BackendKind::Comedi) return;
  resolve_loopbacks(top, rig, ctx);
  const auto n = static_cast<std::size_t>(rig.actuator_count());
  const std::pair<const char*, const std::vector<ComediChannel>*> lists[] = {
      {"valve_outputs", &rig.backend.comedi.valve_outputs},
      {"displacement_inputs", &rig.backend.comedi.displacement_inputs},
      {"pressure_inputs", &rig.backend.comedi.pressure_inputs},
      {"acceleration_inputs", &rig.backend.comedi.acceleration_inputs}};
  for (const auto& [key, list] : lists) {
    if (list->size() != n) {
      ctx.error(mark_at(top, {"backend", "comedi", key}), std::string("backend.comedi.") + key,
                "needs one entry per actuator (" + std::to_string(n) + "), got " +
                    std::to_string(list->size()));
    }
  }
}

void check_ranges(const YAML::Node& top, const RigConfig& rig, YamlContext& ctx) {
  const auto& h = rig.hydraulics;
  if (h.low_pressure_pa >= h.supply_pressure_pa) {
    ctx.error(mark_at(top, {"hydraulics", "low_pressure_pa"}), "hydraulics.low_pressure_pa",
              "must be below supply_pressure_pa");
  }
  const auto check_band = [&](const char* section, const std::array<double, 2>& band) {
    if (band[0] >= band[1] || band[1] >= rig.fs_hz / 2) {
      ctx.error(mark_at(top, {section, "band_hz"}), std::string(section) + ".band_hz",
                "needs low < high < fs/2 (" + std::to_string(rig.fs_hz / 2) + " Hz)");
    }
  };
  check_band("identification", rig.identification.band_hz);
  check_band("iteration", rig.iteration.band_hz);
  // A configured gain above what `set` may reach could never be set back once changed.
  const auto& sv = rig.servo;
  const std::array<std::pair<const char*, double DofGains::*>, 5> kinds = {
      {{"kp", &DofGains::kp},
       {"kv", &DofGains::kv},
       {"ka", &DofGains::ka},
       {"ff_v", &DofGains::ff_v},
       {"ff_a", &DofGains::ff_a}}};
  for (std::size_t d = 0; d < sv.gains.size(); ++d) {
    for (const auto& [key, field] : kinds) {
      if (sv.gains[d].*field <= sv.gain_max.*field) continue;
      const char* dof = dof_name(static_cast<Dof>(d));
      ctx.error(mark_at(top, {"servo", "gains", dof, key}),
                std::string("servo.gains.") + dof + "." + key,
                "is above servo.gain_max." + std::string(key) + " (" +
                    std::to_string(sv.gain_max.*field) + ")");
    }
  }
  if (rig.iteration.probe_hz >= rig.fs_hz / 2) {
    ctx.error(mark_at(top, {"iteration", "probe_hz"}), "iteration.probe_hz",
              "needs a line below fs/2 (" + std::to_string(rig.fs_hz / 2) + " Hz)");
  }
  const double samples = rig.identification.duration_s * rig.fs_hz;
  if (rig.identification.segment > samples / 2) {
    ctx.error(mark_at(top, {"identification", "segment"}), "identification.segment",
              "segment of " + std::to_string(rig.identification.segment) +
                  " samples leaves fewer than 2 segments in duration_s");
  }
  if (rig.specimen && !rig.specimen->table_bearings.empty() &&
      rig.specimen->table_bearings.size() != rig.tables.size()) {
    ctx.error(mark_at(top, {"specimen", "table_bearings"}), "specimen.table_bearings",
              "has " + std::to_string(rig.specimen->table_bearings.size()) +
                  " entries; give one per table (" + std::to_string(rig.tables.size()) +
                  ") or leave it out");
  }
  for (const StrokeConflict& c : stroke_conflicts(rig)) {
    ctx.error(mark_at(top, {"tables", c.table, "actuators", c.actuator, "stroke_m"}),
              indexed(indexed("tables", c.table) + ".actuators", c.actuator) + ".stroke_m",
              "half stroke (" + std::to_string(c.half_stroke_m) +
                  " m) is less than the displacement limit along this actuator (" +
                  std::to_string(c.limit_m) + " m)");
  }
}

}  // namespace

void validate_rig(const YAML::Node& top, RigConfig& rig, YamlContext& ctx) {
  if (rig.tables.empty()) ctx.error(mark_at(top, {"tables"}), "tables", "needs at least one table");
  if (rig.tables.size() > kMaxRigTables) {
    ctx.error(mark_at(top, {"tables"}), "tables",
              "at most " + std::to_string(kMaxRigTables) + " tables are supported, got " +
                  std::to_string(rig.tables.size()));
  }
  if (rig.actuator_count() > kMaxRigActuators) {
    ctx.error(mark_at(top, {"tables"}), "tables",
              "at most " + std::to_string(kMaxRigActuators) +
                  " actuators in all are supported, got " + std::to_string(rig.actuator_count()));
  }
  if (rig.channels.empty()) {
    ctx.error(mark_at(top, {"channels"}), "channels", "needs at least one controlled channel");
  }
  if (rig.channels.size() > kMaxRigChannels) {
    ctx.error(mark_at(top, {"channels"}), "channels",
              "at most " + std::to_string(kMaxRigChannels) +
                  " controlled channels are supported, got " + std::to_string(rig.channels.size()));
  }
  // The caps first, and alone: the checks below look at every pair of items, and 20,000
  // channels took them 12 s (100,000: over 30 s and 400 MB) to say what one line says.
  if (ctx.failed()) return;
  check_unique_names(top, rig, ctx);
  check_geometry(top, rig, ctx);
  check_channels(top, rig, ctx);
  check_faults(top, rig, ctx);
  check_comedi(top, rig, ctx);
  check_ranges(top, rig, ctx);
  check_safety(top, rig, ctx);
}

}  // namespace shake::config
