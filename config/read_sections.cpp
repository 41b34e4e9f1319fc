#include "config/read_sections.hpp"

#include "config/comedi_read.hpp"

#include <algorithm>

namespace shake::config {

void read_rig(MapReader& top, RigConfig& rig) {
  with_section(top, "rig", kReq, [&](MapReader& m) {
    m.string("name", rig.name);
    m.number("fs_hz", rig.fs_hz, in(100.0, 20000.0));
    m.number("gravity_mps2", rig.gravity_mps2, in(9.7, 9.9), kOpt);
  });
}

void read_hydraulics(MapReader& top, HydraulicsConfig& h) {
  with_section(top, "hydraulics", kReq, [&](MapReader& m) {
    m.number("supply_pressure_pa", h.supply_pressure_pa, in(1e6, 42e6));
    m.number("low_pressure_pa", h.low_pressure_pa, in(0.5e6, 42e6), kOpt);
    m.number("return_pressure_pa", h.return_pressure_pa, in(0.0, 2e6), kOpt);
    m.number("low_to_high_delay_s", h.low_to_high_delay_s, in(0.0, 600.0), kOpt);
    m.number("pressure_ramp_s", h.pressure_ramp_s, in(0.01, 60.0), kOpt);
    m.number("bulk_modulus_pa", h.bulk_modulus_pa, in(1e8, 2e9), kOpt);
    m.number("oil_density_kgpm3", h.oil_density_kgpm3, in(700.0, 1000.0), kOpt);
  });
}

void read_actuator_model(MapReader& top, ActuatorModelConfig& a) {
  with_section(top, "actuator", kReq, [&](MapReader& m) {
    m.number("area_m2", a.area_m2, in(1e-5, 1.0));
    m.number("hose_volume_m3", a.hose_volume_m3, positive(0.1), kOpt);
    m.number("leakage_m3ps_per_pa", a.leakage_m3ps_per_pa, non_negative(1e-8), kOpt);
    m.number("coulomb_friction_n", a.coulomb_friction_n, non_negative(1e6), kOpt);
    m.number("viscous_friction_nspm", a.viscous_friction_nspm, non_negative(1e8), kOpt);
    m.number("friction_smoothing_mps", a.friction_smoothing_mps, positive(1.0), kOpt);
    m.number("end_stop_stiffness_npm", a.end_stop_stiffness_npm, positive(1e12), kOpt);
    m.number("end_stop_damping_nspm", a.end_stop_damping_nspm, non_negative(1e10), kOpt);
    with_section(m, "valve", kReq, [&](MapReader& v) {
      v.number("rated_flow_lpm", a.valve.rated_flow_lpm, in(1.0, 20000.0));
      v.number("rated_pressure_drop_pa", a.valve.rated_pressure_drop_pa, in(1e5, 42e6));
      v.number("natural_frequency_hz", a.valve.natural_frequency_hz, in(5.0, 2000.0));
      v.number("damping_ratio", a.valve.damping_ratio, in(0.05, 5.0));
    });
  });
}

void read_tables(MapReader& top, std::vector<TableConfig>& tables) {
  for_each_item(top, "tables", kReq, [&](MapReader& t, int) {
    TableConfig table;
    t.string("name", table.name);
    t.vec3("origin_m", table.origin_m, in(-1000.0, 1000.0));
    with_section(t, "platform", kReq, [&](MapReader& p) {
      p.number("mass_kg", table.platform.mass_kg, in(1.0, 1e6));
      p.vec3("size_m", table.platform.size_m, in(0.01, 100.0));
    });
    for_each_item(t, "actuators", kReq, [&](MapReader& a, int) {
      ActuatorConfig act;
      a.string("name", act.name);
      a.vec3("position_m", act.position_m, in(-100.0, 100.0));
      a.vec3("direction", act.direction, in(-1.0, 1.0));
      a.number("stroke_m", act.stroke_m, {0.0, 2.0, true, false});
      table.actuators.push_back(act);
    });
    tables.push_back(std::move(table));
  });
}

void read_specimen(MapReader& top, std::optional<SpecimenConfig>& specimen) {
  with_section(top, "specimen", kOpt, [&](MapReader& m) {
    SpecimenConfig s;
    m.number("mass_kg", s.mass_kg, in(1.0, 1e7));
    m.vec3("size_m", s.size_m, in(0.01, 1000.0));
    m.number("com_height_m", s.com_height_m, in(0.0, 100.0));
    m.pair("bearing_footprint_m", s.bearing_footprint_m, in(0.01, 100.0));
    for_each_item(m, "table_bearings", kOpt, [&](MapReader& b, int) {
      BearingSetConfig set;
      b.vec3("stiffness_npm", set.stiffness_npm, in(1e3, 1e12));
      b.vec3("damping_nspm", set.damping_nspm, non_negative(1e10));
      s.table_bearings.push_back(set);
    });
    // One set for every table, unless each table has its own.
    const Need alike = s.table_bearings.empty() ? kReq : kOpt;
    const char* common = "`table_bearings` is not given";
    m.when(common).vec3("bearing_stiffness_npm", s.bearing_stiffness_npm, in(1e3, 1e12), alike);
    m.when(common).vec3("bearing_damping_nspm", s.bearing_damping_nspm, non_negative(1e10), alike);
    with_section(m, "flexible", kOpt, [&](MapReader& f) {
      FlexibleDeckConfig d;
      f.number("vertical_bending_stiffness_nm2", d.vertical_bending_stiffness_nm2, in(1e3, 1e14));
      f.number("lateral_bending_stiffness_nm2", d.lateral_bending_stiffness_nm2, in(1e3, 1e14));
      f.number("torsional_stiffness_nm2", d.torsional_stiffness_nm2, in(1e3, 1e14));
      f.number("modal_damping", d.modal_damping, in(0.0, 0.2), kOpt);
      f.integer("modes_per_kind", d.modes_per_kind, 1, 4, kOpt);
      f.integer("elements", d.elements, 8, 100, kOpt);
      s.flexible = d;
    });
    specimen = s;
  });
}

namespace {
void read_sensor(MapReader& parent, const char* key, SensorChannelConfig& c) {
  with_section(parent, key, kOpt, [&](MapReader& m) {
    m.number("range", c.range, positive());
    m.integer("bits", c.bits, 8, 24);
    m.number("noise_rms", c.noise_rms, non_negative());
  });
}

void read_fault(MapReader& f, FaultEvent& e) {
  f.number("time_s", e.time_s, non_negative());
  f.choice("kind", e.kind,
           {{"sensor_dropout", FaultKind::SensorDropout},
            {"sensor_bias", FaultKind::SensorBias},
            {"valve_stuck", FaultKind::ValveStuck},
            {"supply_loss", FaultKind::SupplyLoss},
            {"io_hang", FaultKind::IoHang},
            {"estop", FaultKind::EStop},
            {"pressure_switch", FaultKind::PressureSwitch}});
  const bool needs_actuator = e.kind == FaultKind::SensorDropout ||
                              e.kind == FaultKind::SensorBias || e.kind == FaultKind::ValveStuck;
  f.when("`kind` is `sensor_dropout`, `sensor_bias` or `valve_stuck`")
      .string("actuator", e.actuator, needs_actuator ? kReq : kOpt);
  const bool sensor_fault = e.kind == FaultKind::SensorDropout || e.kind == FaultKind::SensorBias;
  f.when("`kind` is `sensor_dropout` or `sensor_bias`")
      .choice("sensor", e.sensor,
              {{"displacement", SensorKind::Displacement},
               {"pressure", SensorKind::Pressure},
               {"acceleration", SensorKind::Acceleration}},
              sensor_fault ? kReq : kOpt);
  f.when("`kind` is `sensor_dropout`")
      .choice("mode", e.mode,
              {{"stuck", DropoutMode::Stuck},
               {"nan", DropoutMode::NaN},
               {"zero", DropoutMode::Zero},
               {"full_scale", DropoutMode::FullScale}},
              e.kind == FaultKind::SensorDropout ? kReq : kOpt);
  f.when("`kind` is `sensor_bias`")
      .number("bias", e.bias, any_finite(), e.kind == FaultKind::SensorBias ? kReq : kOpt);
  f.when("`kind` is `supply_loss`")
      .number("pressure_pa", e.pressure_pa, non_negative(42e6),
              e.kind == FaultKind::SupplyLoss ? kReq : kOpt);
  f.when("`kind` is `io_hang`")
      .number("duration_s", e.duration_s, in(0.001, 600.0),
              e.kind == FaultKind::IoHang ? kReq : kOpt);
}

}  // namespace

void read_sensors(MapReader& top, SensorsConfig& s) {
  with_section(top, "sensors", kOpt, [&](MapReader& m) {
    read_sensor(m, "displacement", s.displacement);
    read_sensor(m, "pressure", s.pressure);
    read_sensor(m, "acceleration", s.acceleration);
    m.integer("valve_dac_bits", s.valve_dac_bits, 8, 24, kOpt);
  });
}

void read_backend(MapReader& top, BackendConfig& b) {
  with_section(top, "backend", kReq, [&](MapReader& m) {
    m.choice("kind", b.kind, {{"sim", BackendKind::Sim}, {"comedi", BackendKind::Comedi}});
    with_section(m, "sim", kOpt, [&](MapReader& s) {
      s.integer("substeps", b.sim.substeps, 1, 1000, kOpt);
      s.unsigned64("seed", b.sim.seed, kOpt);
      for_each_item(s, "faults", kOpt, [&](MapReader& f, int) {
        FaultEvent e;
        read_fault(f, e);
        b.sim.faults.push_back(e);
      });
      with_section(s, "plant_scale", kOpt, [&](MapReader& p) {
        PlantScaleConfig& k = b.sim.plant_scale;
        p.number("friction", k.friction, non_negative(10.0), kOpt);
        p.number("bulk_modulus", k.bulk_modulus, positive(10.0), kOpt);
        p.number("specimen_mass", k.specimen_mass, positive(10.0), kOpt);
        p.number("valve_bandwidth", k.valve_bandwidth, positive(10.0), kOpt);
        p.number("accelerometer_gain", k.accelerometer_gain, in(0.5, 2.0), kOpt);
      });
    });
    const Need comedi_need = b.kind == BackendKind::Comedi ? kReq : kOpt;
    with_section(m.when("`kind` is `comedi`"), "comedi", comedi_need,
                 [&](MapReader& c) { read_comedi_backend(c, b.comedi); });
  });
}

/// `set`'s default bounds: 3 times the largest configured gain of each kind (feed-forward,
/// about 1 when used, at least 2; a kind left at 0: 1e6), so the operator can tune around the
/// shipped values.
static void derive_gain_max(ServoConfig& s) {
  DofGains top{0, 0, 0, 0, 0};
  for (const auto& g : s.gains) {
    top.kp = std::max(top.kp, g.kp);
    top.kv = std::max(top.kv, g.kv);
    top.ka = std::max(top.ka, g.ka);
    top.ff_v = std::max(top.ff_v, g.ff_v);
    top.ff_a = std::max(top.ff_a, g.ff_a);
  }
  // A kind configured 0 everywhere has no scale to take 3 times of: only the parser's bound,
  // and the stability check is what refuses a value that rings.
  const auto bound = [](double largest) { return largest > 0 ? 3 * largest : 1e6; };
  s.gain_max = {bound(top.kp), bound(top.kv), bound(top.ka), std::max(2.0, 3 * top.ff_v),
                std::max(2.0, 3 * top.ff_a)};
}

void read_servo(MapReader& top, ServoConfig& s) {
  with_section(top, "servo", kReq, [&](MapReader& m) {
    with_section(m, "gains", kReq, [&](MapReader& g) {
      for (int d = 0; d < kDofs; ++d) {
        with_section(g, dof_name(static_cast<Dof>(d)), kReq, [&](MapReader& k) {
          auto& gains = s.gains[static_cast<std::size_t>(d)];
          k.number("kp", gains.kp, non_negative(1e6));
          k.number("kv", gains.kv, non_negative(1e6), kOpt);
          k.number("ka", gains.ka, non_negative(1e6), kOpt);
          k.number("ff_v", gains.ff_v, non_negative(1e6), kOpt);
          k.number("ff_a", gains.ff_a, non_negative(1e6), kOpt);
        });
      }
    });
    m.number("force_balance_gain", s.force_balance_gain, non_negative(1.0), kOpt);
    m.number("valve_limit", s.valve_limit, positive(1.0), kOpt);
    m.number("arm_ramp_s", s.arm_ramp_s, in(0.0, 60.0), kOpt);
    m.number("velocity_filter_hz", s.velocity_filter_hz, in(1.0, 1000.0), kOpt);
    m.number("acceleration_filter_hz", s.acceleration_filter_hz, in(1.0, 1000.0), kOpt);
    derive_gain_max(s);
    with_section(m, "gain_max", kOpt, [&](MapReader& k) {
      k.number("kp", s.gain_max.kp, non_negative(1e6), kOpt);
      k.number("kv", s.gain_max.kv, non_negative(1e6), kOpt);
      k.number("ka", s.gain_max.ka, non_negative(1e6), kOpt);
      k.number("ff_v", s.gain_max.ff_v, non_negative(1e6), kOpt);
      k.number("ff_a", s.gain_max.ff_a, non_negative(1e6), kOpt);
    });
    m.number("min_gain_margin", s.min_gain_margin, in(1.0, 10.0), kOpt);
    with_section(m, "friction_compensation", kOpt, [&](MapReader& f) {
      f.number("coulomb_n", s.friction_compensation.coulomb_n, in(0.0, 1e5), kOpt);
      f.number("smoothing_mps", s.friction_compensation.smoothing_mps, in(1e-5, 1.0), kOpt);
    });
  });
}

void read_limits(MapReader& top, LimitsConfig& l) {
  with_section(top, "limits", kReq, [&](MapReader& m) {
    m.vec3("displacement_m", l.displacement_m, positive(2.0));
    m.vec3("velocity_mps", l.velocity_mps, positive(10.0));
    m.vec3("acceleration_g", l.acceleration_g, positive(50.0));
    m.number("rotation_rad", l.rotation_rad, positive(1.0), kOpt);
    m.number("valve_command", l.valve_command, positive(1.0), kOpt);
  });
}

void read_realtime(MapReader& top, RealtimeConfig& r) {
  with_section(top, "realtime", kOpt, [&](MapReader& m) {
    m.integer("priority", r.priority, 51, 98, kOpt);
    m.integer("cpu", r.cpu, -1, 1023, kOpt);
    m.boolean("require", r.require, kOpt);
    m.integer("max_consecutive_misses", r.max_consecutive_misses, 1, 10000, kOpt);
  });
}

void read_channels(MapReader& top, std::vector<ChannelConfig>& channels) {
  for_each_item(top, "channels", kReq, [&](MapReader& c, int) {
    ChannelConfig ch;
    c.string("name", ch.name);
    c.integer("table", ch.table, 0, 63);
    c.choice("dof", ch.dof,
             {{"x", Dof::X},
              {"y", Dof::Y},
              {"z", Dof::Z},
              {"rx", Dof::Roll},
              {"ry", Dof::Pitch},
              {"rz", Dof::Yaw}});
    channels.push_back(ch);
  });
}

void read_identification(MapReader& top, IdentificationConfig& id) {
  with_section(top, "identification", kOpt, [&](MapReader& m) {
    m.pair("band_hz", id.band_hz, positive(10000.0), kOpt);
    m.number("duration_s", id.duration_s, in(1.0, 3600.0), kOpt);
    m.number("excitation_rms_g", id.excitation_rms_g, positive(5.0), kOpt);
    m.number("excitation_rms_radps2", id.excitation_rms_radps2, positive(50.0), kOpt);
    m.number("fade_s", id.fade_s, non_negative(60.0), kOpt);
    m.number("noise_duration_s", id.noise_duration_s, in(0.0, 600.0), kOpt);
    m.integer("segment", id.segment, 64, 1 << 20, kOpt);
    m.number("overlap", id.overlap, in(0.0, 0.9), kOpt);
    m.number("coherence_min", id.coherence_min, in(0.0, 1.0), kOpt);
    m.boolean("refuse_low_coherence", id.refuse_low_coherence, kOpt);
    m.number("rcond", id.rcond, {0.0, 1.0, true, true}, kOpt);
    m.unsigned64("seed", id.seed, kOpt);
  });
}

void read_iteration(MapReader& top, IterationConfig& it) {
  with_section(top, "iteration", kOpt, [&](MapReader& m) {
    m.choice("method", it.method,
             {{"adaptive", IterationMethod::Adaptive},
              {"traditional", IterationMethod::Traditional},
              {"secant", IterationMethod::Secant}},
             kOpt);
    m.pair("band_hz", it.band_hz, positive(10000.0), kOpt);
    m.number("gain", it.gain, {0.0, 1.0, true, false}, kOpt);
    m.number("learning_gain", it.learning_gain, {0.0, 1.0, true, false}, kOpt);
    m.number("tolerance", it.tolerance, {0.0, 1.0, true, true}, kOpt);
    m.number("max_alpha", it.max_alpha, in(0.1, 100.0), kOpt);
    m.number("broyden_min_cos", it.broyden_min_cos, {0.0, 1.0, false, true}, kOpt);
    m.number("noise_floor_factor", it.noise_floor_factor, in(1.0, 1000.0), kOpt);
    m.number("lead_s", it.lead_s, in(0.0, 60.0), kOpt);
    m.number("secant_band_hz", it.secant_band_hz, in(0.001, 100.0), kOpt);
    m.number("secant_first_gain", it.secant_first_gain, {0.0, 1.0, true, false}, kOpt);
    m.boolean("scale_to_limits", it.scale_to_limits, kOpt);
    m.number("probe_hz", it.probe_hz, positive(10000.0), kOpt);
  });
}

void read_recording(MapReader& top, RecordingConfig& r) {
  with_section(top, "recording", kOpt, [&](MapReader& m) {
    m.boolean("actuator_signals", r.actuator_signals, kOpt);
    m.integer("actuator_every", r.actuator_every, 1, 1000, kOpt);
  });
}

void read_daemon(MapReader& top, DaemonConfig& d) {
  with_section(top, "daemon", kOpt, [&](MapReader& m) {
    m.string("socket_path", d.socket_path, kOpt);
    m.string("socket_group", d.socket_group, kOpt);
    m.string("data_dir", d.data_dir, kOpt);
    m.strings("motion_users", d.motion_users, kOpt);
    m.strings("motion_groups", d.motion_groups, kOpt);
    m.number("watchdog_progress_s", d.watchdog_progress_s, in(0.01, 600.0), kOpt);
    m.integer("max_connections", d.max_connections, 2, 4096, kOpt);
    m.integer("max_connections_per_user", d.max_connections_per_user, 1, 4096, kOpt);
    m.number("first_request_timeout_s", d.first_request_timeout_s, in(0.1, 3600.0), kOpt);
  });
}

}  // namespace shake::config
