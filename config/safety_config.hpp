// The `safety:` section: what the servo thread's safety monitor trips on, and what it does then.
//
// Every limit carries its action. `indicate` publishes and logs a warning and the run goes on;
// `stop` fades the run out to hold (closed loop); `abort` is the fastest safe stop: the valve
// commands go to null in the tick of the trip (measured on the simulated rig to stop shorter
// than the 50 ms ramp and than closed-loop braking: docs/safety.md); `hydraulics_off`
// is an abort that also sets the supply target to 0. Values the loader does not find keep the
// defaults of derive_safety_defaults(), which follow from the rest of the rig (docs/safety.md
// says how).
#pragma once

#include <array>
#include <cstdint>

namespace shake::config {

struct RigConfig;

enum class TripAction : std::uint8_t { Indicate, Stop, Abort, HydraulicsOff };
const char* trip_action_name(TripAction a);

/// One scalar limit and what crossing it does.
struct Limit {
  double limit = 0.0;
  TripAction action = TripAction::Stop;
  bool operator==(const Limit&) const = default;
};

/// A limit per translation axis x, y, z of a table.
struct AxisLimit {
  std::array<double, 3> limit{};
  TripAction action = TripAction::Stop;
  bool operator==(const AxisLimit&) const = default;
};

/// The end-of-stroke trip: it fires when the actuator would come to rest beyond
/// half stroke - margin_m if the valves were nulled now, i.e. at
///     |x| + v reaction_s + max(v / w, v^2 / (2 deceleration_mps2)) >= half stroke - margin_m
/// with v the actuator's velocity toward its nearer end and w = 2 pi oil_column_hz: once the
/// spool has closed, the trapped oil is a spring (travel v / w) until the pressure it builds
/// reaches what the actuators can hold (travel at constant deceleration). At rest, or moving
/// inward, an actuator beyond that line does not trip (a table stopped near its end can be
/// armed there and driven back).
struct StrokeGuardConfig {
  double margin_m = 0.005;          ///< clearance kept to the end-stop cushion
  double reaction_s = 0.004;        ///< detection tick plus the spool's closing time
  double deceleration_mps2 = 35.7;  ///< braking force / mass (derived)
  double oil_column_hz = 14.0;      ///< lowest oil-column mode of a table (derived)
  double velocity_filter_hz = 50;   ///< low-pass of the velocity the guard extrapolates
  bool operator==(const StrokeGuardConfig&) const = default;
};

/// Sensor plausibility from the rig's own redundancy (docs/safety.md for each test).
struct PlausibilityConfig {
  TripAction action = TripAction::Abort;  ///< never `stop`: that closes the loop on the liar
  int frozen_ticks = 50;                  ///< identical readings in a row: stuck (0: off)
  double displacement_parity_m = 1e-3;    ///< LVDT error that explains the LSQ residual
  double acceleration_parity_g = 0.05;    ///< same for the accelerometers
  double parity_filter_hz = 20;           ///< low-pass of the parity residuals
  double kinematic_m = 2e-3;              ///< LVDT against the integrated accelerometer
  double kinematic_hz = 1.0;              ///< crossover of that complementary observer
  double flow_mps = 0.04;                 ///< actuator velocity against the valve's flow ...
  double flow_gain_tolerance = 0.1;       ///< ... plus this fraction of the velocity expected
  double flow_filter_hz = 20;             ///< low-pass of the flow residual
  /// How much slower than actuator.valve.natural_frequency_hz a healthy valve may be (its
  /// bandwidth falls with amplitude and supply pressure): the flow test also allows what a
  /// valve that slow would give beside the modelled one.
  double valve_bandwidth_tolerance = 0.3;
  /// A valve whose flow no longer follows its command (regression slope of the residual on the
  /// modelled flow velocity below -flow_response_slope over flow_response_window_s), judged
  /// where that velocity moved at least flow_response_min_mps (standard deviation).
  double flow_response_slope = 0.5;
  double flow_response_window_s = 0.05;
  double flow_response_min_mps = 0.002;
  /// A valve that does not follow its command cannot be nulled by the servo: the supply must go.
  TripAction valve_action = TripAction::HydraulicsOff;
  /// A parity trip that names a group of sensors waits this long for the accelerometers or
  /// LVDTs (kinematic test) to say which one lies, then trips naming the group.
  double isolation_s = 0.08;
  double displacement_range_m = 0.005;  ///< an LVDT beyond half stroke + this is implausible
  double persistence_s = 0.005;         ///< a test must fail this long in a row to trip
  bool operator==(const PlausibilityConfig&) const = default;
};

struct SupplyGuardConfig {
  double min_fraction = 0.85;  ///< of the stage asked for (low or supply pressure)
  TripAction action = TripAction::Abort;
  bool operator==(const SupplyGuardConfig&) const = default;
};

struct SafetyConfig {
  StrokeGuardConfig stroke;
  TripAction stroke_action = TripAction::Abort;
  // per actuator
  Limit actuator_velocity_mps{1.0, TripAction::Stop};
  Limit actuator_pressure_pa{22.5e6, TripAction::Stop};  ///< |pA - pB|: the force
  Limit force_fight_pa{8e6, TripAction::Abort};          ///< null-space load pressure
  Limit valve_saturation_s{0.25, TripAction::Stop};      ///< valve at its limit this long
  // per table DOF
  AxisLimit dof_displacement_m{{0.11, 0.11, 0.088}, TripAction::Stop};
  Limit dof_rotation_rad{0.03, TripAction::Stop};
  AxisLimit dof_velocity_mps{{1.0, 1.0, 0.75}, TripAction::Stop};
  AxisLimit dof_acceleration_g{{2.25, 2.25, 1.8}, TripAction::Stop};
  /// Between tables: difference of their translation tracking errors (the specimen spans both).
  Limit sync_error_m{0.015, TripAction::Stop};
  PlausibilityConfig plausibility;
  SupplyGuardConfig supply;
  double rest_velocity_mps = 0.01;  ///< every actuator slower than this: the table is at rest
  bool operator==(const SafetyConfig&) const = default;
};

/// The defaults that follow from the rest of `rig` (its limits, supply, masses, valve):
/// docs/safety.md, "The safety monitor", derives each. The loader starts from these before it
/// reads `safety:`.
SafetyConfig derive_safety_defaults(const RigConfig& rig);

}  // namespace shake::config
