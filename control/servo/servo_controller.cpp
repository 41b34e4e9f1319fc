#include "control/servo/servo_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "config/hydraulic_constants.hpp"
namespace shake::control::servo {

const char* mode_name(ServoMode m) {
  switch (m) {
    case ServoMode::Off:
      return "off";
    case ServoMode::Hold:
      return "hold";
    case ServoMode::Drive:
      return "drive";
    case ServoMode::FadeOut:
      return "fade-out";
    case ServoMode::Abort:
      return "abort";
    case ServoMode::OpenLoop:
      return "open-loop";
  }
  return "?";
}

ServoGains ServoGains::from_config(const config::ServoConfig& servo) {
  ServoGains g;
  g.dof = servo.gains;
  g.force_balance_gain = servo.force_balance_gain;
  g.valve_limit = servo.valve_limit;
  g.ramp_s = servo.arm_ramp_s;
  g.friction_n = servo.friction_compensation.coulomb_n;
  g.friction_smoothing_mps = servo.friction_compensation.smoothing_mps;
  return g;
}

ServoModel ServoModel::from_config(const config::RigConfig& rig) {
  ServoModel m;
  m.tables = static_cast<int>(std::min<std::size_t>(rig.tables.size(), kMaxTables));
  m.dt = 1.0 / rig.fs_hz;
  m.gravity = rig.gravity_mps2;
  m.velocity_alpha = std::exp(-2.0 * std::numbers::pi * rig.servo.velocity_filter_hz / rig.fs_hz);
  m.acceleration_alpha =
      std::exp(-2.0 * std::numbers::pi * rig.servo.acceleration_filter_hz / rig.fs_hz);
  const double v0 = config::no_load_velocity_mps(rig);
  const double area = rig.actuator.area_m2;
  int offset = 0;
  for (int t = 0; t < m.tables; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    m.kinematics[ti] = TableKinematics::from_config(rig.tables[ti]);
    m.offset[ti] = offset;
    offset += m.kinematics[ti].actuators;
    m.friction_valve[ti] = ActuatorVector::Zero(m.kinematics[ti].actuators);
    for (int i = 0; i < m.kinematics[ti].actuators; ++i) {
      const double stroke = rig.tables[ti].actuators[static_cast<std::size_t>(i)].stroke_m;
      const double compliance = config::mid_stroke_chamber_m3(rig.actuator, stroke) /
                                (2.0 * rig.hydraulics.bulk_modulus_pa * area * area);
      m.friction_valve[ti](i) = v0 > 0.0 && std::isfinite(v0) ? compliance / v0 : 0.0;
    }
  }
  m.actuators = offset;
  return m;
}

ServoController::ServoController(const config::RigConfig& rig)
    : model_(ServoModel::from_config(rig)), gains_(ServoGains::from_config(rig.servo)) {
  for (int t = 0; t < model_.tables; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    state_.hold[ti].setZero();
    state_.previous_q[ti].setZero();
    state_.a_feedback[ti].setZero();
    state_.last_valve[ti] = ActuatorVector::Zero(model_.kinematics[ti].actuators);
  }
}

void ServoController::arm() noexcept {
  // No hold pose to capture from a measurement that is not finite: stay Off.
  for (int t = 0; t < model_.tables; ++t)
    if (!state_.telemetry[static_cast<std::size_t>(t)].q.allFinite()) return;
  hold_here();
}

void ServoController::hold_here() noexcept {
  // The filters ran through the Off ticks (bumpless) and estimate() keeps them finite.
  for (int t = 0; t < model_.tables; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    state_.hold[ti] = state_.telemetry[ti].q;
    state_.last_valve[ti]
        .setZero();  // what an abort right after arming would ramp: the null of Off
  }
  state_.mode = ServoMode::Hold;
}

bool ServoController::open_loop(int actuator, double offset, std::int64_t ticks) noexcept {
  const bool from = state_.mode == ServoMode::Hold || state_.mode == ServoMode::Off;
  if (!from || actuator < 0 || actuator >= model_.actuators || !std::isfinite(offset)) return false;
  state_.open_return = state_.mode;
  state_.mode = ServoMode::OpenLoop;
  state_.open_actuator = actuator;
  state_.open_offset = offset;
  state_.fade_ticks = 0;
  state_.fade_length = std::max<std::int64_t>(1, ticks);
  return true;
}

std::int64_t ServoController::open_loop_ramp_ticks() const noexcept {
  return std::max<std::int64_t>(1, std::llround(kOpenLoopRampS / model_.dt));
}

double ServoController::open_loop_weight() const noexcept {
  const auto ramp = static_cast<double>(open_loop_ramp_ticks());
  const auto rise = [ramp](double ticks) {
    const double s = std::clamp(ticks / ramp, 0.0, 1.0);
    return 0.5 * (1.0 - std::cos(std::numbers::pi * s));
  };
  // Tick i of n: up over the first ramp ticks from the first, down to the last (never 0, so
  // the first and last ticks move the valve: no tick of the offset is wasted at null).
  const auto i = static_cast<double>(state_.fade_ticks);
  return std::min(rise(i + 1), rise(static_cast<double>(state_.fade_length) - i));
}

void ServoController::start_drive() noexcept {
  if (state_.mode != ServoMode::Hold) return;
  state_.mode = ServoMode::Drive;
  state_.fade_ticks = 0;
  state_.fade_length = std::max<std::int64_t>(1, std::llround(gains_.ramp_s / model_.dt));
}

void ServoController::fade_out() noexcept {
  if (state_.mode == ServoMode::OpenLoop) {
    // Fade out from the weight of the last output (tick i - 1 had rise(i)): down from just
    // below it, a whole ramp from the plateau, and no later than planned.
    const std::int64_t ramp = open_loop_ramp_ticks();
    const std::int64_t i = state_.fade_ticks;
    state_.fade_length =
        std::min(state_.fade_length, i + std::min(std::max<std::int64_t>(i - 1, 0), ramp));
    return;
  }
  if (state_.mode != ServoMode::Drive) return;
  // Continue from the current blend so that a fade-out during the fade-in does not jump: the
  // raised cosine is symmetric, f(1 - s) = 1 - f(s), so the fade-out starts at 1 - s.
  const double s = std::clamp(
      static_cast<double>(state_.fade_ticks) / static_cast<double>(state_.fade_length), 0.0, 1.0);
  state_.mode = ServoMode::FadeOut;
  state_.fade_length = std::max<std::int64_t>(1, std::llround(gains_.ramp_s / model_.dt));
  state_.fade_ticks =
      static_cast<std::int64_t>(std::llround((1.0 - s) * static_cast<double>(state_.fade_length)));
}

void ServoController::abort() noexcept {
  // A second abort (operator, then a fault the coasting table trips) must not restart the
  // ramp from the full command: it keeps ramping.
  if (state_.mode == ServoMode::Off || state_.mode == ServoMode::Abort) return;
  state_.mode = ServoMode::Abort;
  state_.fade_ticks = 0;
  state_.fade_length = std::max<std::int64_t>(1, std::llround(kAbortRampS / model_.dt));
}

void ServoController::disarm() noexcept {
  state_.mode = ServoMode::Off;
}

double ServoController::fade_weight() const noexcept {
  const double s = std::clamp(
      static_cast<double>(state_.fade_ticks) / static_cast<double>(state_.fade_length), 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(std::numbers::pi * s));
}

double ServoController::fade_weight_rate() const noexcept {
  if (state_.fade_ticks >= state_.fade_length) return 0.0;
  const double s = static_cast<double>(state_.fade_ticks) / static_cast<double>(state_.fade_length);
  const double duration = static_cast<double>(state_.fade_length) * model_.dt;
  return 0.5 * std::numbers::pi * std::sin(std::numbers::pi * s) / duration;
}

void ServoController::estimate(int t, const SensorView& sensors) noexcept {
  const auto ti = static_cast<std::size_t>(t);
  const auto& k = model_.kinematics[ti];
  const auto offset = static_cast<std::size_t>(model_.offset[ti]);
  const auto n = static_cast<std::size_t>(k.actuators);
  const Eigen::Map<const ActuatorVector> l(sensors.displacement_m.subspan(offset, n).data(),
                                           k.actuators);
  const Eigen::Map<const ActuatorVector> acc(sensors.acceleration_g.subspan(offset, n).data(),
                                             k.actuators);
  auto& tel = state_.telemetry[ti];
  tel.q.noalias() = k.lsq * l;
  tel.a.noalias() = model_.gravity * (k.lsq * acc);
  if (!tel.q.allFinite() || !tel.a.allFinite()) return;  // keep the filters finite
  if (state_.first_tick) state_.previous_q[ti] = tel.q;
  const Vector6 raw_v = (tel.q - state_.previous_q[ti]) / model_.dt;
  tel.v = model_.velocity_alpha * tel.v + (1.0 - model_.velocity_alpha) * raw_v;
  state_.a_feedback[ti] =
      model_.acceleration_alpha * state_.a_feedback[ti] + (1.0 - model_.acceleration_alpha) * tel.a;
  state_.previous_q[ti] = tel.q;
}

void ServoController::control(int t, const TableCommand& command, const SensorView& sensors,
                              std::span<double> valve) noexcept {
  const auto ti = static_cast<std::size_t>(t);
  const auto& k = model_.kinematics[ti];
  auto& tel = state_.telemetry[ti];
  const Vector6& hold = state_.hold[ti];
  const auto offset = static_cast<std::size_t>(model_.offset[ti]);
  const auto n = static_cast<std::size_t>(k.actuators);
  const double limit = gains_.valve_limit;

  if (state_.mode == ServoMode::Abort) {  // open loop: every valve command ramps to null together
    const double scale = 1.0 - fade_weight();
    for (std::size_t i = 0; i < n; ++i) {
      valve[offset + i] =
          std::clamp(scale * state_.last_valve[ti](static_cast<Eigen::Index>(i)), -limit, limit);
    }
    tel.q_ref = tel.q;
    return;
  }
  if (state_.mode == ServoMode::OpenLoop) {  // no loop: one valve at its offset, the rest null
    const double u = std::clamp(open_loop_weight() * state_.open_offset, -limit, limit);
    for (std::size_t i = 0; i < n; ++i) {
      const bool open = static_cast<int>(offset + i) == state_.open_actuator;
      valve[offset + i] = open ? u : 0.0;
      state_.last_valve[ti](static_cast<Eigen::Index>(i)) =
          valve[offset + i];  // what an abort ramps
    }
    tel.q_ref = tel.q;
    const Eigen::Map<const ActuatorVector> p_load(sensors.pressure_pa.subspan(offset, n).data(),
                                                  k.actuators);
    tel.internal_pressure_pa = (k.internal * p_load).cwiseAbs().maxCoeff();  // the force fight
    return;
  }

  // Reference followed this tick: hold, the command, or a raised-cosine blend of the two.
  Vector6 q_ref = hold, v_ref = Vector6::Zero(), a_ref = Vector6::Zero();
  if (state_.mode == ServoMode::Drive || state_.mode == ServoMode::FadeOut) {
    const bool in = state_.mode == ServoMode::Drive;
    const double w = in ? fade_weight() : 1.0 - fade_weight();
    const double w_rate = in ? fade_weight_rate() : -fade_weight_rate();
    const Vector6 to_command = command.q - hold;
    q_ref = hold + w * to_command;
    v_ref = w * command.v + w_rate * to_command;
    a_ref = w * command.a;
  }
  tel.q_ref = q_ref;

  Vector6 u_dof;
  for (int d = 0; d < 6; ++d) {
    const auto& g = gains_.dof[static_cast<std::size_t>(d)];
    u_dof(d) = g.kp * (q_ref(d) - tel.q(d)) + g.ff_v * v_ref(d) + g.ff_a * a_ref(d) -
               g.kv * tel.v(d) - g.ka * state_.a_feedback[ti](d);
  }

  const Eigen::Map<const ActuatorVector> p_load(sensors.pressure_pa.subspan(offset, n).data(),
                                                k.actuators);
  const ActuatorVector internal = k.internal * p_load;
  tel.internal_pressure_pa = internal.cwiseAbs().maxCoeff();
  ActuatorVector u = k.jacobian * u_dof - gains_.force_balance_gain * internal;
  if (gains_.friction_n > 0.0) {
    const ActuatorVector v = k.jacobian * v_ref;
    const ActuatorVector a = k.jacobian * a_ref;
    const double vs2 = gains_.friction_smoothing_mps * gains_.friction_smoothing_mps;
    for (Eigen::Index i = 0; i < u.size(); ++i) {
      const double r = v(i) * v(i) + vs2;
      const double slope = vs2 / (r * std::sqrt(r));  // s'(v)
      u(i) += model_.friction_valve[ti](i) * gains_.friction_n * slope * a(i);
    }
  }

  for (std::size_t i = 0; i < n; ++i) {
    valve[offset + i] = std::clamp(u(static_cast<Eigen::Index>(i)), -limit, limit);
    state_.last_valve[ti](static_cast<Eigen::Index>(i)) = valve[offset + i];
  }
}

void ServoController::advance_mode() noexcept {
  if (state_.mode == ServoMode::Drive) {
    if (state_.fade_ticks < state_.fade_length) ++state_.fade_ticks;
  } else if (state_.mode == ServoMode::FadeOut || state_.mode == ServoMode::Abort) {
    if (++state_.fade_ticks >= state_.fade_length)
      state_.mode = state_.mode == ServoMode::FadeOut ? ServoMode::Hold : ServoMode::Off;
  } else if (state_.mode == ServoMode::OpenLoop) {
    if (++state_.fade_ticks >= state_.fade_length) {
      if (state_.open_return == ServoMode::Hold) {
        hold_here();
      } else {
        state_.mode = ServoMode::Off;
      }
    }
  }
}

void ServoController::tick(const SensorView& sensors, const RigCommand& command,
                           std::span<double> valve) noexcept {
  for (int t = 0; t < model_.tables; ++t) estimate(t, sensors);
  state_.first_tick = false;
  if (state_.mode == ServoMode::Off) {
    std::fill(valve.begin(), valve.end(), 0.0);
    for (int t = 0; t < model_.tables; ++t)
      state_.telemetry[static_cast<std::size_t>(t)].q_ref =
          state_.hold[static_cast<std::size_t>(t)];
    return;
  }
  for (int t = 0; t < model_.tables; ++t)
    control(t, command[static_cast<std::size_t>(t)], sensors, valve);
  advance_mode();
}

}  // namespace shake::control::servo
