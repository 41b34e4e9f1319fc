// The actuators' friction, measured on the rig: the procedure that sets the servo's friction
// feed-forward (servo.friction_compensation.coulomb_n) from the rig itself, not from a
// datasheet or the simulator's parameter.
//
// With the hydraulics on and the servo holding, each translation the rig's channels iterate
// (x, y, z; every table that has it, in phase, so a specimen spanning them is not stretched)
// plays a slow triangle about the hold: two cycles at 10 mm/s, two at 30 mm/s, 10 mm either
// side (a quarter of the displacement limit on a smaller rig), the corners rounded over
// 0.2 s; 14 s per translation. Each actuator's force (load pressure x piston area) over the steady
// parts, with the servo's commanded stroke velocity, gives its Coulomb and viscous friction
// (control/tuning/friction_fit.hpp), from the run in which it moves fastest.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/tuning/friction_fit.hpp"
#include "daemon/jobs/table_player.hpp"

namespace shake::daemon {

struct FrictionSpec {
  double amplitude_m = 0.010;  ///< either side of the hold (at most a quarter of the limit)
  double slow_mps = 0.010;     ///< first speed
  double fast_mps = 0.030;     ///< second speed
  int cycles = 2;              ///< per speed: full strokes down and up
  double corner_s = 0.20;      ///< a corner's rounding (Hann window over the velocity)
  double settle_s = 0.20;      ///< left out after each corner (the servo's and specimen's ring)
  double hold_s = 0.5;         ///< still, before and after
};

/// One DOF's triangle run: samples x channels, every channel of that translation in phase,
/// the others still; `steady` marks the samples of steady speed.
struct FrictionDrive {
  config::Dof dof = config::Dof::X;
  Eigen::MatrixXd drive_m;
  std::vector<bool> steady;
};
FrictionDrive friction_drive(const config::RigConfig& rig, config::Dof dof,
                             const FrictionSpec& spec = {});

struct ActuatorFriction {
  std::string actuator;
  config::Dof run = config::Dof::X;  ///< the triangle it was measured in
  double peak_speed_mps = 0;         ///< its commanded stroke speed there, at the fast speed
  control::FrictionFit fit;
};

struct FrictionResult {
  enum class Failure : std::uint8_t {
    None,
    NotRecorded,    ///< recording.actuator_signals is off: no load pressures (nothing played)
    NoTranslation,  ///< the channels iterate no translation (nothing played)
    Limits,         ///< a triangle exceeds the limits (nothing played)
    RunEnded,       ///< stopped, aborted or faulted: `outcome` says which
    Unfit,          ///< played, but no actuator's record could be fitted
  };
  Failure failure = Failure::None;
  RunOutcome outcome = RunOutcome::Pending;
  std::string message;                      ///< why it failed, when it did
  std::vector<ActuatorFriction> actuators;  ///< those the triangles moved, in actuator order
  /// The medians over the actuators measured: what servo.friction_compensation.coulomb_n
  /// should be (the feed-forward is one figure for all actuators).
  double coulomb_n = 0;
  double viscous_nspm = 0;
  [[nodiscard]] bool ok() const { return failure == Failure::None; }
};

/// The `set` line that feeds `coulomb_n` forward, to the newton:
/// "set servo.friction_compensation.coulomb_n 487".
std::string friction_set_line(double coulomb_n);

/// Plays the triangles on `player` (needs recording.actuator_signals) and fits each actuator.
/// `progress` gets the DOF's name and the fraction of its run played.
FrictionResult measure_friction(const config::RigConfig& rig, TablePlayer& player,
                                const std::function<void(const std::string&, double)>& progress,
                                const FrictionSpec& spec = {});

}  // namespace shake::daemon
