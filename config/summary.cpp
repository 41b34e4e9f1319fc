#include "config/summary.hpp"

#include <cstdio>
#include <string>

namespace shake::config {
namespace {

std::string format(const char* fmt, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

const char* axis_label(const ActuatorConfig& a) {
  const auto& d = a.direction;
  if (std::abs(d[2]) > 0.9) return "vertical";
  if (std::abs(d[0]) > 0.9) return "along X";
  if (std::abs(d[1]) > 0.9) return "along Y";
  return "inclined";
}

}  // namespace

std::string describe_rig(const RigConfig& rig) {
  std::string out;
  out += format("rig        %s (%s)\n", rig.name.c_str(), rig.source_file.c_str());
  out += format("rates      servo %.0f Hz, %s backend", rig.fs_hz,
                rig.backend.kind == BackendKind::Sim ? "simulated" : "comedi");
  if (rig.backend.kind == BackendKind::Sim) {
    out += format(" (%d substeps/tick, seed %llu, %zu fault event(s))", rig.backend.sim.substeps,
                  static_cast<unsigned long long>(rig.backend.sim.seed),
                  rig.backend.sim.faults.size());
  }
  out += "\n";
  out += format("hydraulics supply %.1f MPa (low stage %.1f MPa), bulk modulus %.2f GPa\n",
                rig.hydraulics.supply_pressure_pa / 1e6, rig.hydraulics.low_pressure_pa / 1e6,
                rig.hydraulics.bulk_modulus_pa / 1e9);
  out += format("actuators  %d in all: area %.4f m^2, valve %.0f L/min @ %.1f MPa, %.0f Hz\n",
                rig.actuator_count(), rig.actuator.area_m2, rig.actuator.valve.rated_flow_lpm,
                rig.actuator.valve.rated_pressure_drop_pa / 1e6,
                rig.actuator.valve.natural_frequency_hz);
  for (const auto& t : rig.tables) {
    int vertical = 0, along_x = 0, along_y = 0, other = 0;
    for (const auto& a : t.actuators) {
      const std::string label = axis_label(a);
      if (label == "vertical")
        ++vertical;
      else if (label == "along X")
        ++along_x;
      else if (label == "along Y")
        ++along_y;
      else
        ++other;
    }
    out += format(
        "table      %s: platform %.0f kg at (%.2f, %.2f, %.2f) m, %zu actuators "
        "(%d vertical, %d along X, %d along Y, %d inclined)\n",
        t.name.c_str(), t.platform.mass_kg, t.origin_m[0], t.origin_m[1], t.origin_m[2],
        t.actuators.size(), vertical, along_x, along_y, other);
  }
  if (rig.specimen) {
    out += format("specimen   %.0f kg on %zu bearings\n", rig.specimen->mass_kg,
                  4 * rig.tables.size());
    for (std::size_t t = 0; t < rig.tables.size(); ++t) {
      const auto k = rig.specimen->bearings_of(t).stiffness_npm;
      out += format("           on %s: k = %.3g/%.3g/%.3g N/m each (x/y/z)\n",
                    rig.tables[t].name.c_str(), k[0], k[1], k[2]);
    }
  } else {
    out += "specimen   none (bare tables)\n";
  }
  out += "channels  ";
  for (const auto& c : rig.channels) {
    out += format(" %s=%s.%s", c.name.c_str(),
                  rig.tables[static_cast<std::size_t>(c.table)].name.c_str(), dof_name(c.dof));
  }
  out += "\n";
  const auto& l = rig.limits;
  out += format(
      "limits     displacement %.3f/%.3f/%.3f m, velocity %.2f/%.2f/%.2f m/s, "
      "acceleration %.2f/%.2f/%.2f g, rotation %.3f rad, valve %.2f\n",
      l.displacement_m[0], l.displacement_m[1], l.displacement_m[2], l.velocity_mps[0],
      l.velocity_mps[1], l.velocity_mps[2], l.acceleration_g[0], l.acceleration_g[1],
      l.acceleration_g[2], l.rotation_rad, l.valve_command);
  const auto& sf = rig.safety;
  out += format(
      "safety     stroke trip %.1f mm before the ends (braking %.1f m/s^2, oil column %.1f Hz), "
      "runtime limits displacement %.3f/%.3f/%.3f m, velocity %.2f/%.2f/%.2f m/s, "
      "acceleration %.2f/%.2f/%.2f g; sensor faults %s, stuck valve %s, supply below %.0f %%\n",
      1e3 * sf.stroke.margin_m, sf.stroke.deceleration_mps2, sf.stroke.oil_column_hz,
      sf.dof_displacement_m.limit[0], sf.dof_displacement_m.limit[1],
      sf.dof_displacement_m.limit[2], sf.dof_velocity_mps.limit[0], sf.dof_velocity_mps.limit[1],
      sf.dof_velocity_mps.limit[2], sf.dof_acceleration_g.limit[0], sf.dof_acceleration_g.limit[1],
      sf.dof_acceleration_g.limit[2], trip_action_name(sf.plausibility.action),
      trip_action_name(sf.plausibility.valve_action), 100 * sf.supply.min_fraction);
  out += format("realtime   SCHED_FIFO %d, cpu %d, %s\n", rig.realtime.priority, rig.realtime.cpu,
                rig.realtime.require ? "required" : "best effort");
  return out;
}

}  // namespace shake::config
