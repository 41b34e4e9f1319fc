// The servo thread's safety monitor: interlocks, sensor plausibility, limits, in one tick.
//
// Every tick, after the servo law has run on the readings (so that its estimates are fresh),
// the monitor runs every test of docs/safety.md, "The safety monitor", and offers what fails,
// in this order of priority (the first one that trips is the trip of the tick):
//   interlocks    e-stop, the power unit's pressure-OK contact
//   sensors       not finite, at full scale, frozen, LVDT beyond the end stops, the LVDT and
//                 accelerometer parities of each table (parity_check.hpp), each actuator's
//                 LVDT against its accelerometer (kinematic_observer.hpp)
//   valves        each actuator's velocity against its valve's flow (flow_check.hpp)
//   supply        against the stage asked for (supply_guard.hpp)
//   stroke        where each actuator would stop (stroke_guard.hpp)
//   limits        force fight, actuator pressure and velocity, DOF velocity, acceleration,
//                 displacement, rotation, valve saturation time, synchronisation error
// A test must fail persistence_s in a row to trip (the e-stop, the pressure-OK contact, a
// non-finite reading and the stroke guard trip at once); an actuator whose readings fail a
// sensor test this tick is not judged by the stroke guard or the limits, so a lying LVDT
// trips as a sensor fault and not as an end of stroke. A trip whose action is `indicate` is
// a warning: it is offered apart and never hides a trip.
//
// Besides the trip, each test leaves whether it fails now, before persistence: that is the
// "cause still present" of a latched trip (cause_present). The motion tests count only
// motion outward (stroke, displacement): a table at rest near its end, or moving back
// inward, has no cause left. Nothing here allocates after construction.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "config/rig_config.hpp"
#include "control/safety/fault_code.hpp"
#include "control/safety/filters.hpp"
#include "control/safety/flow_check.hpp"
#include "control/safety/kinematic_observer.hpp"
#include "control/safety/parity_check.hpp"
#include "control/safety/sensor_checks.hpp"
#include "control/safety/stroke_guard.hpp"
#include "control/safety/supply_guard.hpp"
#include "control/servo/servo_controller.hpp"

namespace shake::control::safety {

/// What the monitor reads in one tick, in global actuator order.
struct Readings {
  std::span<const double> displacement_m;
  std::span<const double> pressure_pa;
  std::span<const double> acceleration_g;
  /// The commands written in the previous tick: what the valves have been doing since.
  std::span<const double> valve;
  double supply_pa = 0;
  double supply_target_pa = 0;  ///< what the pump was asked for
  bool estop_active = false;
  bool supply_ok = true;
};

/// How close normal operation came to each test's threshold: the peak of statistic over
/// threshold (1 trips) while the servo was on, since construction. For commissioning a rig
/// (and the tests that prove there are no false trips): what margin each threshold has.
struct Margins {
  enum Of : std::uint8_t {
    LvdtParity,
    AccelParity,
    Kinematic,
    Flow,
    FlowResponse,
    ForceFight,
    ActuatorPressure,
    ActuatorVelocity,
    DofVelocity,
    DofAcceleration,
    DofDisplacement,
    Rotation,
    Stroke,
    Sync,
    ValveSaturation,
    Supply,
    kCount
  };
  std::array<double, kCount> peak{};
  static const char* name(Of m);
};

class SafetyMonitor {
 public:
  /// Non-RT: sizes and configures every test for `rig`.
  explicit SafetyMonitor(const config::RigConfig& rig);

  /// One tick. \note RT-safe.
  void update(const Readings& r, const servo::ServoController& servo) noexcept;

  /// The trip of this tick (action other than indicate), or null.
  [[nodiscard]] const Trip* trip() const noexcept { return has_trip_ ? &trip_ : nullptr; }
  /// An indicate-level crossing of this tick, or null.
  [[nodiscard]] const Trip* warning() const noexcept { return has_warning_ ? &warning_ : nullptr; }
  /// Whether what tripped `latched` still fails now (before persistence).
  [[nodiscard]] bool cause_present(const Trip& latched) const noexcept;
  [[nodiscard]] SupplyStage supply_stage() const noexcept { return supply_.stage(); }
  /// Every actuator slower than rest_velocity_mps for the last kRestTicks ticks.
  [[nodiscard]] bool at_rest() const noexcept { return rest_ticks_ >= kRestTicks; }
  [[nodiscard]] const Margins& margins() const noexcept { return margins_; }
  /// A latched sensor fault blames the sensors of `actuators` until clear_blame() (reset): their
  /// valves' stuck-valve tests are not judged meanwhile, so that a reading that comes back
  /// (an LVDT back from full scale jumps: a flow no null valve gives) or lies on implicates no
  /// valve. The stroke and limit tests go on with whatever the sensor reads now. RT-safe.
  void blame(std::uint32_t actuators) noexcept { blamed_ |= actuators; }
  void clear_blame() noexcept { blamed_ = 0; }
  [[nodiscard]] bool blamed(int i) const noexcept {
    return (blamed_ >> static_cast<unsigned>(i)) & 1u;
  }

  // Diagnostics (tests, tuning): the statistics as of the last update.
  [[nodiscard]] double flow_response_slope(int i) const noexcept;
  [[nodiscard]] double stroke_stop_position(int i) const noexcept {
    return stroke_.stop_position(i);
  }
  [[nodiscard]] double parity_error(int table, int kind) const noexcept;
  [[nodiscard]] double force_fight(int table) const noexcept;

  static constexpr int kRestTicks = 20;

 private:
  using Mask = std::uint64_t;  ///< bits 0-31 actuators, 32-55 table DOFs, 63 the rig
  static constexpr unsigned kDofBit = 32;
  static constexpr unsigned kRigBit = 63;
  static Mask actuator_bit(int i) { return Mask{1} << static_cast<unsigned>(i); }
  static Mask dof_bit(int table, int dof) {
    return Mask{1} << (kDofBit + static_cast<unsigned>(6 * table + dof));
  }
  static Mask trip_mask(const Trip& t);

  void note(Margins::Of m, double ratio) noexcept { note(m, ratio, live_); }
  /// For the tests judged also with the servo off (stroke and flow, while pressurised).
  void note(Margins::Of m, double ratio, bool judged) noexcept {
    if (judged && ratio > margins_.peak[m]) margins_.peak[m] = ratio;
  }
  /// Records a test that fails now (call it only then); trips it if `tripped` (the first
  /// trip of the tick wins).
  void offer(const Trip& t, Mask where, bool tripped) noexcept;
  [[nodiscard]] Trip make(FaultCode code, config::TripAction action) const noexcept;

  void check_interlocks(const Readings& r, bool live) noexcept;
  void check_sensors(const Readings& r) noexcept;
  void check_redundancy(const Readings& r) noexcept;
  void check_valves(const Readings& r, bool live) noexcept;
  void check_supply(const Readings& r, bool live) noexcept;
  void check_stroke(const Readings& r, bool live) noexcept;
  void check_actuator_limits(const Readings& r, const servo::ServoController& servo,
                             bool live) noexcept;
  void check_dof_limits(const servo::ServoController& servo, bool live) noexcept;
  void track_rest() noexcept;
  /// Narrows a parity trip's group to the one actuator whose kinematic residual stands out.
  void isolate(Trip& t, int table) const noexcept;
  [[nodiscard]] bool table_finite(const Readings& r, int table) const noexcept;
  [[nodiscard]] bool table_suspect(int table) const noexcept;
  /// Any LVDT of the table fails a test (its least-squares estimates are not the motion).
  [[nodiscard]] bool table_lvdt_suspect(int table) const noexcept;
  void lvdt_velocities(const servo::ServoController& servo) noexcept;
  void mark_suspect(int kind, std::uint32_t actuators) noexcept {
    suspect_ |= actuators;
    suspect_kind_[static_cast<std::size_t>(kind)] |= actuators;
  }
  [[nodiscard]] bool suspect_kind(int kind, int i) const noexcept {
    return (suspect_kind_[static_cast<std::size_t>(kind)] >> static_cast<unsigned>(i)) & 1u;
  }
  [[nodiscard]] bool suspect(int i) const noexcept {
    return (suspect_ >> static_cast<unsigned>(i)) & 1u;
  }

  const config::SafetyConfig cfg_;
  double gravity_;
  double fs_;
  int tables_ = 0;
  int actuators_ = 0;
  std::array<servo::TableKinematics, config::kMaxRigTables> kinematics_{};
  std::array<int, config::kMaxRigTables> offset_{};
  std::array<int, config::kMaxRigActuators> table_of_{};

  SensorChecks sensors_;
  std::array<ParityCheck, config::kMaxRigTables> lvdt_parity_{};
  std::array<ParityCheck, config::kMaxRigTables> accel_parity_{};
  std::array<ParityCheck, config::kMaxRigTables> pressure_parity_{};
  std::array<KinematicObserver, config::kMaxRigActuators> observer_{};
  std::array<FlowCheck, config::kMaxRigActuators> flow_{};
  StrokeGuard stroke_;
  SupplyGuard supply_;

  // persistence of each test, per place
  std::array<std::array<Persistence, config::kMaxRigActuators>, kSensorKinds> saturated_{};
  std::array<Persistence, config::kMaxRigActuators> range_{}, kinematic_{}, flow_trip_{};
  std::array<Persistence, config::kMaxRigTables> lvdt_trip_{}, accel_trip_{}, fight_trip_{};
  std::array<Persistence, config::kMaxRigActuators> act_velocity_{}, act_pressure_{};
  std::array<int, config::kMaxRigActuators> saturated_valve_ticks_{};
  std::array<std::array<Persistence, 6>, config::kMaxRigTables> dof_position_{}, dof_velocity_{},
      dof_acceleration_{};
  std::array<std::array<Persistence, 3>, config::kMaxRigTables> sync_{};
  Persistence supply_trip_;
  int saturation_need_ticks_ = 1;
  int rest_ticks_ = 0;

  /// Each actuator's velocity: from its own LVDT and accelerometer (kinematic observer), or
  /// from the table's LVDTs alone (the servo's estimate, low-passed) while its accelerometer
  /// is suspect.
  std::array<double, config::kMaxRigActuators> velocity_{};
  std::array<LowPass, config::kMaxRigActuators> lvdt_velocity_{};
  std::uint32_t restart_ = 0;  ///< observers to restart once their readings are back
  std::array<std::array<int, 2>, config::kMaxRigTables> ambiguous_ticks_{};  ///< parity holds
  int isolation_ticks_ = 0;
  std::uint32_t suspect_ = 0;  ///< actuators with a failing sensor test this tick
  std::array<std::uint32_t, kSensorKinds> suspect_kind_{};  ///< the same, per sensor kind
  std::uint32_t blamed_ = 0;  ///< actuators whose sensor a latched sensor fault blames
  bool live_ = false;       ///< the servo drives the valves this tick
  int open_actuator_ = -1;  ///< the valve of an open-loop offset (servo OpenLoop), -1 if none
  Margins margins_{};
  std::array<Mask, kFaultCodes> failing_{};
  Trip trip_{}, warning_{};
  bool has_trip_ = false, has_warning_ = false;
};

}  // namespace shake::control::safety
