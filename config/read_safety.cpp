// The `safety:` section (docs/configuration.md, "Configuration reference"). Every key is
// optional: what is not given keeps derive_safety_defaults(), so this runs after the sections
// those come from.
#include "config/read_sections.hpp"

namespace shake::config {
namespace {

bool read_action(MapReader& m, const char* key, TripAction& out) {
  return m.choice(key, out,
                  {{"indicate", TripAction::Indicate},
                   {"stop", TripAction::Stop},
                   {"abort", TripAction::Abort},
                   {"hydraulics_off", TripAction::HydraulicsOff}},
                  kOpt);
}

void read_limit(MapReader& parent, const char* key, Limit& l, const Bounds& bounds) {
  with_section(parent, key, kOpt, [&](MapReader& m) {
    m.number("limit", l.limit, bounds, kOpt);
    read_action(m, "action", l.action);
  });
}

void read_axis_limit(MapReader& parent, const char* key, AxisLimit& l, const Bounds& bounds) {
  with_section(parent, key, kOpt, [&](MapReader& m) {
    m.vec3("limit", l.limit, bounds, kOpt);
    read_action(m, "action", l.action);
  });
}

void read_plausibility(MapReader& m, PlausibilityConfig& p) {
  read_action(m, "action", p.action);
  m.integer("frozen_ticks", p.frozen_ticks, 0, 100000, kOpt);
  m.number("displacement_parity_m", p.displacement_parity_m, positive(1.0), kOpt);
  m.number("acceleration_parity_g", p.acceleration_parity_g, positive(50.0), kOpt);
  m.number("parity_filter_hz", p.parity_filter_hz, in(0.1, 1000.0), kOpt);
  m.number("kinematic_m", p.kinematic_m, positive(1.0), kOpt);
  m.number("kinematic_hz", p.kinematic_hz, in(0.01, 50.0), kOpt);
  m.number("flow_mps", p.flow_mps, positive(100.0), kOpt);
  m.number("flow_gain_tolerance", p.flow_gain_tolerance, in(0.0, 10.0), kOpt);
  m.number("valve_bandwidth_tolerance", p.valve_bandwidth_tolerance, in(0.0, 0.9), kOpt);
  read_action(m, "valve_action", p.valve_action);
  m.number("isolation_s", p.isolation_s, in(0.0, 1.0), kOpt);
  m.number("flow_filter_hz", p.flow_filter_hz, in(0.1, 1000.0), kOpt);
  m.number("flow_response_slope", p.flow_response_slope, in(0.05, 0.95), kOpt);
  m.number("flow_response_window_s", p.flow_response_window_s, in(0.005, 1.0), kOpt);
  m.number("flow_response_min_mps", p.flow_response_min_mps, positive(10.0), kOpt);
  m.number("displacement_range_m", p.displacement_range_m, non_negative(1.0), kOpt);
  m.number("persistence_s", p.persistence_s, in(0.0, 1.0), kOpt);
}

}  // namespace

void read_safety(MapReader& top, const RigConfig& rig, SafetyConfig& s) {
  s = derive_safety_defaults(rig);
  with_section(top, "safety", kOpt, [&](MapReader& m) {
    with_section(m, "stroke", kOpt, [&](MapReader& k) {
      // Not 0: a stroke guard with no margin or no reaction time brakes only at the cushion
      // (the interlock effectively off).
      k.number("margin_m", s.stroke.margin_m, in(0.0005, 1.0), kOpt);
      k.number("reaction_s", s.stroke.reaction_s, in(0.001, 1.0), kOpt);
      k.number("deceleration_mps2", s.stroke.deceleration_mps2, positive(1e4), kOpt);
      k.number("oil_column_hz", s.stroke.oil_column_hz, in(0.1, 1000.0), kOpt);
      k.number("velocity_filter_hz", s.stroke.velocity_filter_hz, in(1.0, 1000.0), kOpt);
      read_action(k, "action", s.stroke_action);
    });
    with_section(m, "actuator", kOpt, [&](MapReader& a) {
      read_limit(a, "velocity_mps", s.actuator_velocity_mps, positive(100.0));
      read_limit(a, "pressure_pa", s.actuator_pressure_pa, positive(100e6));
      read_limit(a, "force_fight_pa", s.force_fight_pa, positive(100e6));
      read_limit(a, "valve_saturation_s", s.valve_saturation_s, positive(600.0));
    });
    with_section(m, "dof", kOpt, [&](MapReader& d) {
      read_axis_limit(d, "displacement_m", s.dof_displacement_m, positive(10.0));
      read_limit(d, "rotation_rad", s.dof_rotation_rad, positive(1.0));
      read_axis_limit(d, "velocity_mps", s.dof_velocity_mps, positive(100.0));
      read_axis_limit(d, "acceleration_g", s.dof_acceleration_g, positive(100.0));
    });
    read_limit(m, "sync_error_m", s.sync_error_m, positive(10.0));
    with_section(m, "plausibility", kOpt,
                 [&](MapReader& p) { read_plausibility(p, s.plausibility); });
    with_section(m, "supply", kOpt, [&](MapReader& p) {
      // Below a tenth of the stage asked for, a supply loss would never latch.
      p.number("min_fraction", s.supply.min_fraction, {0.1, 1.0, false, true}, kOpt);
      read_action(p, "action", s.supply.action);
    });
    m.number("rest_velocity_mps", s.rest_velocity_mps, positive(10.0), kOpt);
  });
}

}  // namespace shake::config
