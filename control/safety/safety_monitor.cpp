// The monitor's frame: construction, the tick, trips offered, causes; and the sensor tests.
// The tests of motion (valves, supply, stroke, limits) are in safety_limits.cpp.
#include <algorithm>
#include <cmath>

#include "control/safety/safety_monitor.hpp"

namespace shake::control::safety {

using config::TripAction;

SafetyMonitor::SafetyMonitor(const config::RigConfig& rig)
    : cfg_(rig.safety),
      gravity_(rig.gravity_mps2),
      fs_(rig.fs_hz),
      tables_(static_cast<int>(std::min<std::size_t>(rig.tables.size(), config::kMaxRigTables))),
      actuators_(std::min(rig.actuator_count(), config::kMaxRigActuators)),
      sensors_(rig),
      stroke_(rig),
      supply_(rig) {
  const double fs = rig.fs_hz;
  const auto& p = cfg_.plausibility;
  const int need = std::max(1, static_cast<int>(std::lround(p.persistence_s * fs)));
  const double parity_alpha = LowPass::pole(p.parity_filter_hz, fs);
  const double flow_alpha = LowPass::pole(p.flow_filter_hz, fs);
  const double window_alpha = std::exp(-1.0 / (fs * p.flow_response_window_s));
  int offset = 0;
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const auto& table = rig.tables[ti];
    kinematics_[ti] = servo::TableKinematics::from_config(table);
    offset_[ti] = offset;
    lvdt_parity_[ti].configure(kinematics_[ti], parity_alpha);
    accel_parity_[ti].configure(kinematics_[ti], parity_alpha);
    pressure_parity_[ti].configure(kinematics_[ti], parity_alpha);
    for (const auto& a : table.actuators) {
      const auto i = static_cast<std::size_t>(offset++);
      table_of_[i] = t;
      observer_[i].configure(p.kinematic_hz, fs);
      lvdt_velocity_[i].alpha = LowPass::pole(cfg_.stroke.velocity_filter_hz, fs);
      flow_[i].configure(FlowConstants::from_config(rig, a.stroke_m), flow_alpha, window_alpha);
    }
  }
  const auto set_need = [&](auto& list) {
    for (auto& x : list) x.need = need;
  };
  for (auto& kind : saturated_) set_need(kind);
  set_need(range_);
  set_need(kinematic_);
  set_need(flow_trip_);
  set_need(lvdt_trip_);
  set_need(accel_trip_);
  set_need(fight_trip_);
  set_need(act_velocity_);
  set_need(act_pressure_);
  for (int t = 0; t < config::kMaxRigTables; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    set_need(dof_position_[ti]);
    set_need(dof_velocity_[ti]);
    set_need(dof_acceleration_[ti]);
    set_need(sync_[ti]);
  }
  supply_trip_.need = need;
  isolation_ticks_ = static_cast<int>(std::lround(p.isolation_s * fs));
  saturation_need_ticks_ =
      std::max(1, static_cast<int>(std::lround(cfg_.valve_saturation_s.limit * fs)));
}

const char* Margins::name(Of m) {
  static constexpr const char* kNames[kCount] = {"lvdt_parity",
                                                 "accel_parity",
                                                 "kinematic",
                                                 "flow",
                                                 "flow_response",
                                                 "force_fight",
                                                 "actuator_pressure",
                                                 "actuator_velocity",
                                                 "dof_velocity",
                                                 "dof_acceleration",
                                                 "dof_displacement",
                                                 "rotation",
                                                 "stroke",
                                                 "sync",
                                                 "valve_saturation",
                                                 "supply"};
  return kNames[m];
}

Trip SafetyMonitor::make(FaultCode code, TripAction action) const noexcept {
  Trip t;
  t.code = code;
  t.action = action;
  return t;
}

void SafetyMonitor::offer(const Trip& t, Mask where, bool tripped) noexcept {
  failing_[static_cast<std::size_t>(t.code)] |= where;
  if (!tripped) return;
  if (t.action == TripAction::Indicate) {
    if (!has_warning_) warning_ = t;
    has_warning_ = true;
    return;
  }
  if (!has_trip_) trip_ = t;
  has_trip_ = true;
}

SafetyMonitor::Mask SafetyMonitor::trip_mask(const Trip& t) {
  if (t.dof >= 0 && t.table >= 0) return dof_bit(t.table, t.dof);
  if (t.actuator >= 0) return actuator_bit(t.actuator) | Mask{t.candidates};
  return Mask{1} << kRigBit;
}

bool SafetyMonitor::cause_present(const Trip& latched) const noexcept {
  const Mask m = trip_mask(latched);
  if (is_sensor_fault(latched.code)) {
    // A sensor that failed one test and now fails another is still not to be trusted.
    for (FaultCode c : {FaultCode::SensorInvalid, FaultCode::SensorSaturated,
                        FaultCode::SensorFrozen, FaultCode::SensorImplausible}) {
      if ((failing_[static_cast<std::size_t>(c)] & m) != 0) return true;
    }
    return false;
  }
  const bool failing = (failing_[static_cast<std::size_t>(latched.code)] & m) != 0;
  // An end of stroke is gone once the table has come to rest inside the stroke.
  if (latched.code == FaultCode::StrokeLimit) return failing || !at_rest();
  return failing;
}

void SafetyMonitor::update(const Readings& r, const servo::ServoController& servo) noexcept {
  failing_.fill(0);
  has_trip_ = has_warning_ = false;
  suspect_ = 0;
  suspect_kind_.fill(0);
  const bool live = servo.mode() != servo::ServoMode::Off;
  // Stroke and flow are judged also while the pump is asked for pressure with the valves at
  // null (the low stage of `hydraulics on`, and `hydraulics low` for commissioning, which may
  // last): a valve that sticks open there must trip before its actuator reaches the end stop.
  // The other limits ask something of the servo and wait for it.
  const bool pressurised = live || r.supply_target_pa > 0;
  live_ = live;
  // An open-loop valve offset (commissioning) pushes one actuator against the others at null:
  // blocked, its chambers pressurised with the servo off, it leaves the load-flow model the
  // stuck-valve tests rest on. That valve is judged by the offset's own reading (moved or
  // pushed, or neither) instead, through the offset and an abort's ramp of it; its flow check
  // starts afresh once its command is back at null (Off) or the servo holds again.
  const servo::ServoMode mode = servo.mode();
  int open = -1;
  if (mode == servo::ServoMode::OpenLoop) {
    open = servo.state().open_actuator;
  } else if (mode == servo::ServoMode::Abort) {
    open = open_actuator_;
  }
  if (open != open_actuator_ && open_actuator_ >= 0) {
    flow_[static_cast<std::size_t>(open_actuator_)].reset();
  }
  open_actuator_ = open;
  check_interlocks(r, live);
  lvdt_velocities(servo);
  check_sensors(r);
  check_redundancy(r);
  check_valves(r, pressurised);
  check_supply(r, live);
  check_stroke(r, pressurised);
  check_actuator_limits(r, servo, live);
  check_dof_limits(servo, live);
  track_rest();
}

void SafetyMonitor::check_interlocks(const Readings& r, bool live) noexcept {
  const Mask rig = Mask{1} << kRigBit;
  if (r.estop_active) offer(make(FaultCode::EStop, TripAction::HydraulicsOff), rig, true);
  // With the valves at null an open contact asks nothing of the controller (a power unit may
  // open it whenever it is stopped); under servo control it is an interlock.
  Trip t = make(FaultCode::SupplyNotOk, TripAction::HydraulicsOff);
  if (!r.supply_ok) offer(t, rig, live);
}

void SafetyMonitor::check_sensors(const Readings& r) noexcept {
  sensors_.update(r.displacement_m, r.pressure_pa, r.acceleration_g);
  const TripAction action = cfg_.plausibility.action;
  const auto sensor_trip = [&](FaultCode code, Evidence evidence, int kind, int i, double value,
                               double limit) {
    Trip t = make(code, action);
    t.evidence = evidence;
    t.sensor = static_cast<std::int8_t>(kind);
    t.actuator = static_cast<std::int16_t>(i);
    t.table = static_cast<std::int8_t>(table_of_[static_cast<std::size_t>(i)]);
    t.candidates = 1u << static_cast<unsigned>(i);
    t.value = value;
    t.limit = limit;
    return t;
  };
  // In order of priority, each test over every channel before the next.
  for (int k = 0; k < kSensorKinds; ++k)
    for (int i = 0; i < actuators_; ++i)
      if (sensors_.invalid(k, i)) {
        offer(
            sensor_trip(FaultCode::SensorInvalid, Evidence::Range, k, i, sensors_.reading(k, i), 0),
            actuator_bit(i), true);
      }
  for (int k = 0; k < kSensorKinds; ++k) {
    for (int i = 0; i < actuators_; ++i) {
      const bool sat = sensors_.saturated(k, i);
      const bool tripped =
          saturated_[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)].step(sat);
      if (sat) {
        offer(sensor_trip(FaultCode::SensorSaturated, Evidence::Range, k, i, sensors_.reading(k, i),
                          sensors_.full_scale(k)),
              actuator_bit(i), tripped);
      }
    }
  }
  for (int k = 0; k < kSensorKinds; ++k)
    for (int i = 0; i < actuators_; ++i)
      if (sensors_.frozen(k, i)) {
        offer(sensor_trip(FaultCode::SensorFrozen, Evidence::Frozen, k, i, sensors_.reading(k, i),
                          sensors_.frozen_ticks()),
              actuator_bit(i), true);
      }
  for (int i = 0; i < actuators_; ++i) {
    const bool out = sensors_.out_of_range(i);
    const bool tripped = range_[static_cast<std::size_t>(i)].step(out);
    if (out) {
      offer(sensor_trip(FaultCode::SensorImplausible, Evidence::Range, 0, i, sensors_.reading(0, i),
                        sensors_.half_stroke(i) + cfg_.plausibility.displacement_range_m),
            actuator_bit(i), tripped);
    }
    const std::uint32_t bit = 1u << static_cast<unsigned>(i);
    for (int k = 0; k < kSensorKinds; ++k) {
      if (sensors_.invalid(k, i) || sensors_.saturated(k, i) || sensors_.frozen(k, i))
        mark_suspect(k, bit);
    }
    if (sensors_.out_of_range(i)) mark_suspect(0, bit);
  }
}

bool SafetyMonitor::table_finite(const Readings& r, int table) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  for (int j = 0; j < kinematics_[ti].actuators; ++j) {
    const auto i = static_cast<std::size_t>(offset_[ti] + j);
    if (!std::isfinite(r.displacement_m[i]) || !std::isfinite(r.pressure_pa[i]) ||
        !std::isfinite(r.acceleration_g[i])) {
      return false;
    }
  }
  return true;
}

void SafetyMonitor::isolate(Trip& t, int table) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  double best = 0, second = 0;
  int who = -1;
  for (int j = 0; j < kinematics_[ti].actuators; ++j) {
    const int i = offset_[ti] + j;
    if (((t.candidates >> static_cast<unsigned>(i)) & 1u) == 0) continue;
    const double e = std::abs(observer_[static_cast<std::size_t>(i)].innovation());
    if (e > best) {
      second = best;
      best = e;
      who = i;
    } else {
      second = std::max(second, e);
    }
  }
  // The accelerometers say which one moved differently from what its LVDT reads.
  if (who >= 0 && best >= 0.25 * cfg_.plausibility.kinematic_m && best >= 3.0 * second) {
    t.actuator = static_cast<std::int16_t>(who);
    t.candidates = 1u << static_cast<unsigned>(who);
  }
}

void SafetyMonitor::check_redundancy(const Readings& r) noexcept {
  const auto& p = cfg_.plausibility;
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const auto off = static_cast<std::size_t>(offset_[ti]);
    // A non-finite reading has tripped already; keep the filters out of it.
    if (table_finite(r, t)) {
      lvdt_parity_[ti].update(r.displacement_m.data() + off);
      accel_parity_[ti].update(r.acceleration_g.data() + off);
      pressure_parity_[ti].update(r.pressure_pa.data() + off);
    }
    for (int j = 0; j < kinematics_[ti].actuators; ++j) {
      const auto i = off + static_cast<std::size_t>(j);
      const std::uint32_t bit = 1u << static_cast<unsigned>(i);
      const int n = static_cast<int>(i);
      // A clipped or missing reading has no place in an integral: restart once it is back.
      if (sensors_.invalid(0, n) || sensors_.invalid(2, n) || sensors_.saturated(2, n)) {
        restart_ |= bit;
        continue;
      }
      if (restart_ & bit) {
        observer_[i].restart(r.displacement_m[i], lvdt_velocity_[i].y,
                             gravity_ * r.acceleration_g[i]);
        restart_ &= ~bit;
      } else {
        observer_[i].update(r.displacement_m[i], gravity_ * r.acceleration_g[i]);
      }
    }
  }
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const int off = offset_[ti];
    const ParityCheck::Explanation le = lvdt_parity_[ti].explain();
    const ParityCheck::Explanation ae = accel_parity_[ti].explain();
    const bool lvdt_fails = std::abs(le.error) >= p.displacement_parity_m;
    const bool accel_fails = std::abs(ae.error) >= p.acceleration_parity_g;
    note(Margins::LvdtParity, std::abs(le.error) / p.displacement_parity_m);
    note(Margins::AccelParity, std::abs(ae.error) / p.acceleration_parity_g);
    for (int j = 0; j < kinematics_[ti].actuators; ++j) {
      const int i = off + j;
      const double e = observer_[static_cast<std::size_t>(i)].innovation();
      const bool fails = std::abs(e) >= p.kinematic_m;
      note(Margins::Kinematic, std::abs(e) / p.kinematic_m);
      const bool tripped = kinematic_[static_cast<std::size_t>(i)].step(fails);
      if (!fails) continue;
      // The LVDT or the accelerometer: the parity that fails says which, if one does.
      if (!accel_fails) mark_suspect(0, 1u << static_cast<unsigned>(i));
      if (!lvdt_fails) mark_suspect(2, 1u << static_cast<unsigned>(i));
      Trip k = make(FaultCode::SensorImplausible, p.action);
      k.evidence = Evidence::Kinematic;
      k.sensor = lvdt_fails ? 0 : accel_fails ? 2 : kNoIndex;  // which parity agrees, if one
      k.actuator = static_cast<std::int16_t>(i);
      k.table = static_cast<std::int8_t>(t);
      k.candidates = 1u << static_cast<unsigned>(i);
      k.value = e;
      k.limit = p.kinematic_m;
      offer(k, actuator_bit(i), tripped);
    }
    const auto parity_trip = [&](const ParityCheck::Explanation& x, bool fails, Persistence& per,
                                 int& ambiguous, int sensor, double limit) {
      bool tripped = per.step(fails);
      if (!fails) {
        ambiguous = 0;
        return;
      }
      Trip q = make(FaultCode::SensorImplausible, p.action);
      q.evidence = Evidence::Parity;
      q.sensor = static_cast<std::int8_t>(sensor);
      q.table = static_cast<std::int8_t>(t);
      q.actuator = static_cast<std::int16_t>(off + x.sensor);
      q.candidates = x.candidates << static_cast<unsigned>(off);
      q.value = x.error;
      q.limit = limit;
      isolate(q, t);
      // A group is named only once the kinematic test has had isolation_s to single one out.
      const bool group = (q.candidates & (q.candidates - 1)) != 0;
      if (tripped && group && ++ambiguous < isolation_ticks_) tripped = false;
      mark_suspect(sensor, q.candidates);
      offer(q, Mask{x.candidates} << static_cast<unsigned>(off), tripped);
    };
    parity_trip(le, lvdt_fails, lvdt_trip_[ti], ambiguous_ticks_[ti][0], 0,
                p.displacement_parity_m);
    parity_trip(ae, accel_fails, accel_trip_[ti], ambiguous_ticks_[ti][1], 2,
                p.acceleration_parity_g);
  }
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool own = !suspect_kind(2, i) && (restart_ >> static_cast<unsigned>(i) & 1u) == 0;
    velocity_[k] = own ? observer_[k].velocity() : lvdt_velocity_[k].y;
  }
}

void SafetyMonitor::lvdt_velocities(const servo::ServoController& servo) noexcept {
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const auto& k = kinematics_[ti];
    const servo::ActuatorVector v = k.jacobian * servo.telemetry(t).v;
    for (int j = 0; j < k.actuators; ++j) {
      if (std::isfinite(v(j))) lvdt_velocity_[static_cast<std::size_t>(offset_[ti] + j)].step(v(j));
    }
  }
}

double SafetyMonitor::flow_response_slope(int i) const noexcept {
  return flow_[static_cast<std::size_t>(i)].response_slope();
}

double SafetyMonitor::parity_error(int table, int kind) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  const ParityCheck& c = kind == 0   ? lvdt_parity_[ti]
                         : kind == 1 ? pressure_parity_[ti]
                                     : accel_parity_[ti];
  return c.explain().error;
}

}  // namespace shake::control::safety
