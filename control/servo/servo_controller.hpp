// The inner loop of all tables: kinematics, three-variable control, force balance.
//
// Per table and tick (all fixed-capacity Eigen types, no allocation, no exceptions):
//   q = P l,  a = P (g * a_acc)                            measured DOF displacement and accel.
//   v = lowpass(dq/dt)                                     filtered differentiator
//   u_dof = kp (q_ref - q) + ff_v v_ref + ff_a a_ref - kv v - ka lowpass(a)   per DOF (TVC)
// The acceleration feedback is low-passed: unfiltered, its loop through valve, oil column and
// the platform alone (the specimen decouples at high frequency) has a gain near 1 at ~100 Hz
// with more than 180 degrees of lag, and large drives set it ringing.
//   u     = J u_dof - k_fb N p_L + u_f                     valve commands, clamped to +-limit
// J u_dof turns DOF velocity demands into actuator velocity demands (a valve command is, to
// first order, an actuator velocity). N p_L is the load pressure that produces no platform
// wrench: the force fight of the redundant actuators, driven to zero by valve commands in the
// same null space (they compress oil, they move nothing).
//   u_f,i = c_i / v0 * Fc * d/dt s(v_i),  s(v) = v / sqrt(v^2 + vs^2),  v_i = (J v_ref)_i
// is the friction feed-forward (off when Fc = 0): where actuator i's commanded velocity
// reverses, its Coulomb friction flips by 2 Fc, and the chambers must first change their
// pressure difference by 2 Fc / A. The valve gives that oil as the command reverses, not after
// the piston has stuck: the piston velocity c_i dF/dt (c_i = V / (2 beta A^2), the oil
// column's compliance at mid-stroke), in valve units through the no-load velocity v0.
// d/dt s(v) = s'(v) (J a_ref)_i with s' = vs^2 / (v^2 + vs^2)^1.5, so a command with no
// reversal gets none.
//
// Modes: Off (valves at null), Hold (position hold at the captured hold pose), Drive (follow
// the command, faded in from hold over arm_ramp_s: bumpless), FadeOut (the command fades back
// to hold over arm_ramp_s while it still plays, then Hold), Abort (the last valve commands
// ramp open-loop to null within kAbortRampS, then Off). Abort does not close the loop on any
// reference: falling back to the hold pose would command kp (hold - q) at once, a jump that
// reverses a moving table; ramping what the valves were doing only decelerates it.
// OpenLoop (commissioning: `valve`): every valve at null but one, which holds a small offset
// for a set time, faded in and out over kOpenLoopRampS; then back to the mode it came from:
// Off (valve polarity is checked before any loop is closed on it), or Hold at the pose
// measured then (the table has moved, and pulling it back is not what was asked). A stop ends
// the offset through the same fade; an abort ramps it to null like any other output.
//
// The estimator's filters skip a tick whose measurement is not finite (the station faults on
// it), so one bad sample never outlives a reset; arming refuses a pose that is not finite.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "config/rig_config.hpp"
#include "control/servo/rig_command.hpp"
#include "control/servo/table_kinematics.hpp"

namespace shake::control::servo {

enum class ServoMode : std::uint8_t { Off, Hold, Drive, FadeOut, Abort, OpenLoop };
const char* mode_name(ServoMode m);

/// Gains that may be swapped between ticks (validated and prepared off the RT thread).
struct ServoGains {
  std::array<config::DofGains, 6> dof{};
  double force_balance_gain = 0.0;
  double valve_limit = 1.0;
  double ramp_s = 1.0;
  double friction_n = 0.0;              ///< Fc of the friction feed-forward (0: off)
  double friction_smoothing_mps = 1.0;  ///< vs
  static ServoGains from_config(const config::ServoConfig& servo);
};

/// Sensor values of every actuator of the rig, in global actuator order.
struct SensorView {
  std::span<const double> displacement_m;
  std::span<const double> pressure_pa;
  std::span<const double> acceleration_g;
};

/// What the controller measured and commanded for one table in the last tick.
struct TableTelemetry {
  Vector6 q = Vector6::Zero();      ///< measured DOF displacement
  Vector6 v = Vector6::Zero();      ///< estimated DOF velocity
  Vector6 a = Vector6::Zero();      ///< measured DOF acceleration, m/s^2
  Vector6 q_ref = Vector6::Zero();  ///< reference actually followed (after fades)
  double internal_pressure_pa = 0;  ///< max |N p_L| over the table's actuators
};

/// What the controller knows of the rig, fixed when it is built: no tick changes it.
struct ServoModel {
  int tables = 0;
  int actuators = 0;  ///< over all tables
  double dt = 1e-3;
  double gravity = 9.80665;
  double velocity_alpha = 0.0;      ///< pole of the differentiator's low-pass
  double acceleration_alpha = 0.0;  ///< pole of the acceleration feedback's low-pass
  std::array<TableKinematics, kMaxTables> kinematics{};
  std::array<int, kMaxTables> offset{};  ///< first global actuator index of each table
  /// Per actuator: c_i / v0, valve command per N/s of friction force rate (see u_f above).
  std::array<ActuatorVector, kMaxTables> friction_valve{};
  static ServoModel from_config(const config::RigConfig& rig);
};

/// What the ticks change: the estimator's filters, hold poses, the last outputs, the mode and
/// its fade. The whole of the controller's memory between two ticks.
struct ServoState {
  std::array<TableTelemetry, kMaxTables> telemetry{};
  std::array<Vector6, kMaxTables> a_feedback{};
  std::array<Vector6, kMaxTables> hold{};
  std::array<Vector6, kMaxTables> previous_q{};
  /// Last closed-loop output (0 at arm): what Abort ramps to null (it is not updated then).
  std::array<ActuatorVector, kMaxTables> last_valve{};
  ServoMode mode = ServoMode::Off;
  std::int64_t fade_ticks = 0;   ///< ticks since the current fade began
  std::int64_t fade_length = 1;  ///< ticks the current fade lasts (OpenLoop: the whole offset)
  int open_actuator = -1;        ///< OpenLoop: the valve offset (global actuator index)
  double open_offset = 0;        ///< OpenLoop: its command at the plateau
  ServoMode open_return = ServoMode::Hold;  ///< OpenLoop: Hold or Off after it
  bool first_tick = true;
};

/// The law: a const ServoModel, a ServoState, and the gains (swapped between ticks).
class ServoController {
 public:
  static constexpr double kAbortRampS = 0.05;
  static constexpr double kOpenLoopRampS = 0.02;

  /// Non-RT: precomputes kinematics of every table.
  explicit ServoController(const config::RigConfig& rig);

  // --- RT-safe: noexcept, no allocation -------------------------------------------------
  /// Off -> Hold at the measured pose (bumpless: the first output is the same as at null).
  void arm() noexcept;
  /// Hold -> Drive, fading the command in from the hold pose.
  void start_drive() noexcept;
  /// Drive -> FadeOut -> Hold; OpenLoop: the offset fades out now, then Hold.
  void fade_out() noexcept;
  /// Any -> Abort -> Off: valve commands ramp to null within kAbortRampS.
  void abort() noexcept;
  /// Hold or Off -> OpenLoop: valve `actuator` (global index) at `offset` for `ticks` (fades
  /// included), every other valve at null; then back: Hold at the pose measured then, or Off.
  /// False in any other mode or for an actuator that is not the rig's.
  bool open_loop(int actuator, double offset, std::int64_t ticks) noexcept;
  /// Any -> Off at once (valves null).
  void disarm() noexcept;
  void set_gains(const ServoGains& gains) noexcept { gains_ = gains; }

  /// One servo tick: estimate, control law, valve commands into `valve` (global order).
  void tick(const SensorView& sensors, const RigCommand& command, std::span<double> valve) noexcept;

  [[nodiscard]] ServoMode mode() const noexcept { return state_.mode; }
  [[nodiscard]] int tables() const noexcept { return model_.tables; }
  [[nodiscard]] const TableTelemetry& telemetry(int table) const noexcept {
    return state_.telemetry[static_cast<std::size_t>(table)];
  }
  [[nodiscard]] const ServoModel& model() const noexcept { return model_; }
  [[nodiscard]] const ServoState& state() const noexcept { return state_; }
  [[nodiscard]] const ServoGains& gains() const noexcept { return gains_; }
  [[nodiscard]] const TableKinematics& kinematics(int table) const noexcept {
    return model_.kinematics[static_cast<std::size_t>(table)];
  }

 private:
  void estimate(int t, const SensorView& sensors) noexcept;
  void control(int t, const TableCommand& command, const SensorView& sensors,
               std::span<double> valve) noexcept;
  void advance_mode() noexcept;
  /// Hold at the measured pose (arm(), and the end of an open-loop offset).
  void hold_here() noexcept;
  [[nodiscard]] double open_loop_weight() const noexcept;            ///< fade in, plateau, fade out
  [[nodiscard]] std::int64_t open_loop_ramp_ticks() const noexcept;  ///< kOpenLoopRampS
  [[nodiscard]] double fade_weight() const noexcept;                 ///< raised cosine 0 -> 1
  [[nodiscard]] double fade_weight_rate() const noexcept;            ///< d/dt of it, 1/s

  const ServoModel model_;
  ServoState state_;
  ServoGains gains_;
};

}  // namespace shake::control::servo
