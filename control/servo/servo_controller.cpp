#include "control/servo/servo_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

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
  }
  return "?";
}

ServoGains ServoGains::from_config(const config::ServoConfig& servo) {
  ServoGains g;
  g.dof = servo.gains;
  g.force_balance_gain = servo.force_balance_gain;
  g.valve_limit = servo.valve_limit;
  g.ramp_s = servo.arm_ramp_s;
  return g;
}

ServoController::ServoController(const config::RigConfig& rig)
    : tables_(static_cast<int>(std::min<std::size_t>(rig.tables.size(), kMaxTables))),
      dt_(1.0 / rig.fs_hz),
      gravity_(rig.gravity_mps2),
      velocity_alpha_(std::exp(-2.0 * std::numbers::pi * rig.servo.velocity_filter_hz / rig.fs_hz)),
      acceleration_alpha_(
          std::exp(-2.0 * std::numbers::pi * rig.servo.acceleration_filter_hz / rig.fs_hz)),
      gains_(ServoGains::from_config(rig.servo)) {
  int offset = 0;
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    kinematics_[ti] = TableKinematics::from_config(rig.tables[ti]);
    offset_[ti] = offset;
    offset += kinematics_[ti].actuators;
    hold_[ti].setZero();
    previous_q_[ti].setZero();
    a_feedback_[ti].setZero();
    last_valve_[ti] = ActuatorVector::Zero(kinematics_[ti].actuators);
  }
}

void ServoController::arm() noexcept {
  // No hold pose to capture from a measurement that is not finite: stay Off.
  for (int t = 0; t < tables_; ++t)
    if (!telemetry_[static_cast<std::size_t>(t)].q.allFinite()) return;
  // The filters ran through the Off ticks (bumpless) and estimate() keeps them finite.
  for (int t = 0; t < tables_; ++t) {
    const auto ti = static_cast<std::size_t>(t);
    hold_[ti] = telemetry_[ti].q;
    last_valve_[ti].setZero();  // what an abort right after arming would ramp: the null of Off
  }
  mode_ = ServoMode::Hold;
}

void ServoController::start_drive() noexcept {
  if (mode_ != ServoMode::Hold) return;
  mode_ = ServoMode::Drive;
  fade_ticks_ = 0;
  fade_length_ = std::max<std::int64_t>(1, std::llround(gains_.ramp_s / dt_));
}

void ServoController::fade_out() noexcept {
  if (mode_ != ServoMode::Drive) return;
  // Continue from the current blend so that a fade-out during the fade-in does not jump: the
  // raised cosine is symmetric, f(1 - s) = 1 - f(s), so the fade-out starts at 1 - s.
  const double s =
      std::clamp(static_cast<double>(fade_ticks_) / static_cast<double>(fade_length_), 0.0, 1.0);
  mode_ = ServoMode::FadeOut;
  fade_length_ = std::max<std::int64_t>(1, std::llround(gains_.ramp_s / dt_));
  fade_ticks_ =
      static_cast<std::int64_t>(std::llround((1.0 - s) * static_cast<double>(fade_length_)));
}

void ServoController::abort() noexcept {
  // A second abort (operator, then a fault the coasting table trips) must not restart the
  // ramp from the full command: it keeps ramping.
  if (mode_ == ServoMode::Off || mode_ == ServoMode::Abort) return;
  mode_ = ServoMode::Abort;
  fade_ticks_ = 0;
  fade_length_ = std::max<std::int64_t>(1, std::llround(kAbortRampS / dt_));
}

void ServoController::disarm() noexcept {
  mode_ = ServoMode::Off;
}

void ServoController::set_hold(int table, const Vector6& q) noexcept {
  if (table >= 0 && table < tables_) hold_[static_cast<std::size_t>(table)] = q;
}

double ServoController::fade_weight() const noexcept {
  const double s =
      std::clamp(static_cast<double>(fade_ticks_) / static_cast<double>(fade_length_), 0.0, 1.0);
  return 0.5 * (1.0 - std::cos(std::numbers::pi * s));
}

double ServoController::fade_weight_rate() const noexcept {
  if (fade_ticks_ >= fade_length_) return 0.0;
  const double s = static_cast<double>(fade_ticks_) / static_cast<double>(fade_length_);
  const double duration = static_cast<double>(fade_length_) * dt_;
  return 0.5 * std::numbers::pi * std::sin(std::numbers::pi * s) / duration;
}

double ServoController::fade_progress() const noexcept {
  if (mode_ != ServoMode::Drive && mode_ != ServoMode::FadeOut && mode_ != ServoMode::Abort) {
    return 1.0;
  }
  return std::min(1.0, static_cast<double>(fade_ticks_) / static_cast<double>(fade_length_));
}

void ServoController::estimate(int t, const SensorView& sensors) noexcept {
  const auto ti = static_cast<std::size_t>(t);
  const auto& k = kinematics_[ti];
  const auto offset = static_cast<std::size_t>(offset_[ti]);
  const auto n = static_cast<std::size_t>(k.actuators);
  const Eigen::Map<const ActuatorVector> l(sensors.displacement_m.subspan(offset, n).data(),
                                           k.actuators);
  const Eigen::Map<const ActuatorVector> acc(sensors.acceleration_g.subspan(offset, n).data(),
                                             k.actuators);
  auto& tel = telemetry_[ti];
  tel.q.noalias() = k.lsq * l;
  tel.a.noalias() = gravity_ * (k.lsq * acc);
  if (!tel.q.allFinite() || !tel.a.allFinite()) return;  // keep the filters finite
  if (first_tick_) previous_q_[ti] = tel.q;
  const Vector6 raw_v = (tel.q - previous_q_[ti]) / dt_;
  tel.v = velocity_alpha_ * tel.v + (1.0 - velocity_alpha_) * raw_v;
  a_feedback_[ti] = acceleration_alpha_ * a_feedback_[ti] + (1.0 - acceleration_alpha_) * tel.a;
  previous_q_[ti] = tel.q;
}

void ServoController::control(int t, const TableCommand& command, const SensorView& sensors,
                              std::span<double> valve) noexcept {
  const auto ti = static_cast<std::size_t>(t);
  const auto& k = kinematics_[ti];
  auto& tel = telemetry_[ti];
  const Vector6& hold = hold_[ti];
  const auto offset = static_cast<std::size_t>(offset_[ti]);
  const auto n = static_cast<std::size_t>(k.actuators);
  const double limit = gains_.valve_limit;

  if (mode_ == ServoMode::Abort) {  // open loop: every valve command ramps to null together
    const double scale = 1.0 - fade_weight();
    for (std::size_t i = 0; i < n; ++i) {
      valve[offset + i] =
          std::clamp(scale * last_valve_[ti](static_cast<Eigen::Index>(i)), -limit, limit);
    }
    tel.q_ref = tel.q;
    return;
  }

  // Reference followed this tick: hold, the command, or a raised-cosine blend of the two.
  Vector6 q_ref = hold, v_ref = Vector6::Zero(), a_ref = Vector6::Zero();
  if (mode_ == ServoMode::Drive || mode_ == ServoMode::FadeOut) {
    const bool in = mode_ == ServoMode::Drive;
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
               g.kv * tel.v(d) - g.ka * a_feedback_[ti](d);
  }

  const Eigen::Map<const ActuatorVector> p_load(sensors.pressure_pa.subspan(offset, n).data(),
                                                k.actuators);
  const ActuatorVector internal = k.internal * p_load;
  tel.internal_pressure_pa = internal.cwiseAbs().maxCoeff();
  const ActuatorVector u = k.jacobian * u_dof - gains_.force_balance_gain * internal;

  for (std::size_t i = 0; i < n; ++i) {
    valve[offset + i] = std::clamp(u(static_cast<Eigen::Index>(i)), -limit, limit);
    last_valve_[ti](static_cast<Eigen::Index>(i)) = valve[offset + i];
  }
}

void ServoController::advance_mode() noexcept {
  if (mode_ == ServoMode::Drive) {
    if (fade_ticks_ < fade_length_) ++fade_ticks_;
  } else if (mode_ == ServoMode::FadeOut || mode_ == ServoMode::Abort) {
    if (++fade_ticks_ >= fade_length_)
      mode_ = mode_ == ServoMode::FadeOut ? ServoMode::Hold : ServoMode::Off;
  }
}

void ServoController::tick(const SensorView& sensors, const RigCommand& command,
                           std::span<double> valve) noexcept {
  for (int t = 0; t < tables_; ++t) estimate(t, sensors);
  first_tick_ = false;
  if (mode_ == ServoMode::Off) {
    std::fill(valve.begin(), valve.end(), 0.0);
    for (int t = 0; t < tables_; ++t)
      telemetry_[static_cast<std::size_t>(t)].q_ref = hold_[static_cast<std::size_t>(t)];
    return;
  }
  for (int t = 0; t < tables_; ++t)
    control(t, command[static_cast<std::size_t>(t)], sensors, valve);
  advance_mode();
}

}  // namespace shake::control::servo
