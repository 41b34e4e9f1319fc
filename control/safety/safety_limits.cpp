// The monitor's tests of motion: valves against flow, supply, stroke, and the limits.
#include <algorithm>
#include <cmath>

#include "control/safety/safety_monitor.hpp"

namespace shake::control::safety {

using config::TripAction;

void SafetyMonitor::check_valves(const Readings& r, bool live) noexcept {
  const auto& p = cfg_.plausibility;
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool readable = std::isfinite(r.pressure_pa[k]) && std::isfinite(r.supply_pa);
    const double res =
        readable ? flow_[k].update(r.valve[k], r.pressure_pa[k], r.supply_pa, velocity_[k]) : 0.0;
    // Beyond an absolute floor, the valve's flow-gain tolerance of what it should give, and
    // what a healthy valve at the slow end of its bandwidth would give beside the model.
    const double allowed = p.flow_mps + p.flow_gain_tolerance * std::abs(flow_[k].expected()) +
                           flow_[k].bandwidth_spread();
    // Below that floor (small motion), the flow's response to the valve's own command.
    const bool excited = flow_[k].response_excitation() >= p.flow_response_min_mps;
    const double slope = flow_[k].response_slope();
    // The flow model rests on the load pressure: a pressure reading that repeats itself may
    // be a transducer gone to zero or stuck, which the frozen test names within frozen_ticks.
    // Until it does or the reading moves again, the valve is neither judged nor cleared
    // (its persistence holds): the sensor is blamed before the valve its reading implicates.
    // A live transducer repeats a reading rarely (20 ADC steps of noise: ~1 % of ticks).
    if (sensors_.frozen_ticks() > 0 && sensors_.unchanged(1, i) > 0) continue;
    const bool judged = readable && !suspect(i) && !blamed(i) && i != open_actuator_;
    if (judged) note(Margins::Flow, std::abs(res) / allowed, live);
    if (judged && excited) note(Margins::FlowResponse, -slope / p.flow_response_slope, live);
    const bool too_far = std::abs(res) >= allowed;
    const bool unresponsive = excited && slope <= -p.flow_response_slope;
    const bool fails = judged && live && (too_far || unresponsive);
    const bool tripped = flow_trip_[k].step(fails);
    if (!fails) continue;
    Trip t = make(FaultCode::ValveStuck, p.valve_action);
    t.evidence = too_far ? Evidence::Flow : Evidence::Response;
    t.actuator = static_cast<std::int16_t>(i);
    t.table = static_cast<std::int8_t>(table_of_[k]);
    t.candidates = 1u << static_cast<unsigned>(i);
    t.value = too_far ? res : slope;
    t.limit = too_far ? allowed : -p.flow_response_slope;
    offer(t, actuator_bit(i), tripped);
  }
}

void SafetyMonitor::check_supply(const Readings& r, bool live) noexcept {
  supply_.update(r.supply_pa, r.supply_target_pa);
  note(Margins::Supply, supply_.drop_used());
  const bool tripped = supply_trip_.step(live && supply_.low());
  if (!supply_.low()) return;
  Trip t = make(FaultCode::SupplyLoss, cfg_.supply.action);
  t.value = supply_.measured();
  t.limit = supply_.threshold();
  offer(t, Mask{1} << kRigBit, tripped);
}

void SafetyMonitor::check_stroke(const Readings& r, bool live) noexcept {
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(r.displacement_m[k])) continue;
    stroke_.update(i, r.displacement_m[k], velocity_[k]);
    // A lying sensor of the table trips as a sensor fault, not as an end of stroke.
    if (table_suspect(table_of_[k])) continue;
    note(Margins::Stroke, stroke_.stop_position(i) / stroke_.line(i), live);
    if (!stroke_.tripped(i)) continue;
    Trip t = make(FaultCode::StrokeLimit, cfg_.stroke_action);
    t.actuator = static_cast<std::int16_t>(i);
    t.table = static_cast<std::int8_t>(table_of_[k]);
    t.candidates = 1u << static_cast<unsigned>(i);
    t.value = stroke_.stop_position(i);
    t.limit = stroke_.line(i);
    offer(t, actuator_bit(i), live);
  }
}

void SafetyMonitor::check_actuator_limits(const Readings& r, const servo::ServoController& servo,
                                          bool live) noexcept {
  const auto actuator_trip = [&](FaultCode code, const config::Limit& l, int i, double value) {
    Trip t = make(code, l.action);
    t.actuator = static_cast<std::int16_t>(i);
    t.table = static_cast<std::int8_t>(table_of_[static_cast<std::size_t>(i)]);
    t.candidates = 1u << static_cast<unsigned>(i);
    t.value = value;
    t.limit = l.limit;
    return t;
  };
  // The force fight: a table's null-space load pressure, known to within a parity group.
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    const ParityCheck& pp = pressure_parity_[ti];
    int worst = -1;
    double fight = 0;
    for (int j = 0; j < kinematics_[ti].actuators; ++j) {
      if (std::abs(pp.residual(j)) <= fight) continue;
      fight = std::abs(pp.residual(j));
      worst = j;
    }
    note(Margins::ForceFight, fight / cfg_.force_fight_pa.limit);
    const bool fails = fight >= cfg_.force_fight_pa.limit;
    const bool tripped = fight_trip_[ti].step(live && fails);
    if (!fails) continue;
    Trip f = actuator_trip(FaultCode::LimitForceFight, cfg_.force_fight_pa, offset_[ti] + worst,
                           pp.residual(worst));
    f.candidates = pp.explain().candidates << static_cast<unsigned>(offset_[ti]);
    offer(f, Mask{f.candidates} | actuator_bit(f.actuator), tripped);
  }
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool judged = live && !table_suspect(table_of_[k]);
    const double p = r.pressure_pa[k];
    const bool high = std::abs(p) >= cfg_.actuator_pressure_pa.limit;
    if (judged) note(Margins::ActuatorPressure, std::abs(p) / cfg_.actuator_pressure_pa.limit);
    const bool p_trip = act_pressure_[k].step(judged && high);
    if (high)
      offer(actuator_trip(FaultCode::LimitPressure, cfg_.actuator_pressure_pa, i, p),
            actuator_bit(i), p_trip);
    const double v = stroke_.velocity(i);
    const bool fast = std::abs(v) >= cfg_.actuator_velocity_mps.limit;
    if (judged) note(Margins::ActuatorVelocity, std::abs(v) / cfg_.actuator_velocity_mps.limit);
    const bool v_trip = act_velocity_[k].step(judged && fast);
    if (fast)
      offer(actuator_trip(FaultCode::LimitVelocity, cfg_.actuator_velocity_mps, i, v),
            actuator_bit(i), v_trip);
  }
  const double limit = servo.gains().valve_limit;
  for (int i = 0; i < actuators_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    int& ticks = saturated_valve_ticks_[k];
    ticks = live && std::abs(r.valve[k]) >= 0.999 * limit ? ticks + 1 : 0;
    note(Margins::ValveSaturation, static_cast<double>(ticks) / saturation_need_ticks_);
    if (ticks < saturation_need_ticks_) continue;
    offer(actuator_trip(FaultCode::LimitValveSaturation, cfg_.valve_saturation_s, i, ticks / fs_),
          actuator_bit(i), !suspect(i));
  }
}

void SafetyMonitor::check_dof_limits(const servo::ServoController& servo, bool live) noexcept {
  const double creep = cfg_.rest_velocity_mps;
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    // Estimates from a suspect sensor are not the table's motion: its trip comes instead.
    const bool judged = live && !table_suspect(t);
    const auto& tel = servo.telemetry(t);
    const auto dof_trip = [&](FaultCode code, config::TripAction action, int d, double value,
                              double lim) {
      Trip x = make(code, action);
      x.table = static_cast<std::int8_t>(t);
      x.dof = static_cast<std::int8_t>(d);
      x.value = value;
      x.limit = lim;
      return x;
    };
    for (int d = 0; d < 3; ++d) {
      const auto dd = static_cast<std::size_t>(d);
      const double v = tel.v(d), a = tel.a(d) / gravity_;
      const bool fast = std::abs(v) >= cfg_.dof_velocity_mps.limit[dd];
      if (judged) {
        note(Margins::DofVelocity, std::abs(v) / cfg_.dof_velocity_mps.limit[dd]);
        note(Margins::DofAcceleration, std::abs(a) / cfg_.dof_acceleration_g.limit[dd]);
      }
      const bool v_trip = dof_velocity_[ti][dd].step(judged && fast);
      if (fast)
        offer(dof_trip(FaultCode::LimitVelocity, cfg_.dof_velocity_mps.action, d, v,
                       cfg_.dof_velocity_mps.limit[dd]),
              dof_bit(t, d), v_trip);
      const bool hard = std::abs(a) >= cfg_.dof_acceleration_g.limit[dd];
      const bool a_trip = dof_acceleration_[ti][dd].step(judged && hard);
      if (hard)
        offer(dof_trip(FaultCode::LimitAcceleration, cfg_.dof_acceleration_g.action, d, a,
                       cfg_.dof_acceleration_g.limit[dd]),
              dof_bit(t, d), a_trip);
    }
    for (int d = 0; d < 6; ++d) {
      const auto dd = static_cast<std::size_t>(d);
      const bool rotation = d >= 3;
      const double lim = rotation ? cfg_.dof_rotation_rad.limit : cfg_.dof_displacement_m.limit[dd];
      // Outward only: a table stopped beyond the limit may be driven back.
      const double q = tel.q(d), outward = q >= 0 ? tel.v(d) : -tel.v(d);
      const bool beyond = std::abs(q) >= lim && outward > creep;
      if (judged) note(rotation ? Margins::Rotation : Margins::DofDisplacement, std::abs(q) / lim);
      const bool tripped = dof_position_[ti][dd].step(judged && beyond);
      if (!beyond) continue;
      offer(dof_trip(rotation ? FaultCode::LimitRotation : FaultCode::LimitDisplacement,
                     rotation ? cfg_.dof_rotation_rad.action : cfg_.dof_displacement_m.action, d, q,
                     lim),
            dof_bit(t, d), tripped);
    }
    if (t == 0) continue;
    // Synchronisation: this table's tracking error against table 0's, per translation.
    const auto& ref = servo.telemetry(0);
    for (int d = 0; d < 3; ++d) {
      const auto dd = static_cast<std::size_t>(d);
      const double e = (tel.q(d) - tel.q_ref(d)) - (ref.q(d) - ref.q_ref(d));
      const bool off = std::abs(e) >= cfg_.sync_error_m.limit;
      if (judged) note(Margins::Sync, std::abs(e) / cfg_.sync_error_m.limit);
      const bool tripped = sync_[ti][dd].step(judged && off);
      if (off)
        offer(
            dof_trip(FaultCode::LimitSync, cfg_.sync_error_m.action, d, e, cfg_.sync_error_m.limit),
            dof_bit(t, d), tripped);
    }
  }
}

bool SafetyMonitor::table_lvdt_suspect(int table) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  const std::uint32_t mine = ((1u << static_cast<unsigned>(kinematics_[ti].actuators)) - 1u)
                             << static_cast<unsigned>(offset_[ti]);
  return (suspect_kind_[0] & mine) != 0;
}

bool SafetyMonitor::table_suspect(int table) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  const std::uint32_t mine = ((1u << static_cast<unsigned>(kinematics_[ti].actuators)) - 1u)
                             << static_cast<unsigned>(offset_[ti]);
  return (suspect_ & mine) != 0;
}

void SafetyMonitor::track_rest() noexcept {
  // Judged by every actuator whose velocity can be trusted: from its own sensors, or from the
  // table's LVDTs while its accelerometer is suspect (a clipping accelerometer of a table
  // bouncing on its oil columns must not make it look at rest).
  double fastest = 0;
  for (int i = 0; i < actuators_; ++i) {
    const bool untrusted =
        suspect_kind(0, i) ||
        (suspect_kind(2, i) && table_lvdt_suspect(table_of_[static_cast<std::size_t>(i)]));
    if (!untrusted) fastest = std::max(fastest, std::abs(stroke_.velocity(i)));
  }
  rest_ticks_ = fastest < cfg_.rest_velocity_mps ? rest_ticks_ + 1 : 0;
}

double SafetyMonitor::force_fight(int table) const noexcept {
  const auto ti = static_cast<std::size_t>(table);
  double fight = 0;
  for (int j = 0; j < kinematics_[ti].actuators; ++j)
    fight = std::max(fight, std::abs(pressure_parity_[ti].residual(j)));
  return fight;
}

}  // namespace shake::control::safety
