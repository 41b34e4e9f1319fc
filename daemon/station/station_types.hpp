// What crosses between the servo thread and the rest of the daemon: commands in, sample
// records and status out. All trivially copyable, so they travel through SpscRing.
#pragma once

#include <array>
#include <cstdint>

#include "control/safety/fault_code.hpp"
#include "control/safety/supply_guard.hpp"
#include "control/servo/servo_controller.hpp"
#include "hal/frames.hpp"

namespace shake::daemon {

inline constexpr int kMaxChannels = config::kMaxRigChannels;
struct PlayRun;

/// Commands of the job thread (the ring's one producer). Stop, abort and gain changes do not
/// travel here: any thread may ask for them without waiting (ServoStation::request_stop,
/// request_abort, offer_gains).
enum class StationCommandKind : std::uint8_t {
  Arm,        ///< Off -> Hold at the measured pose
  Disarm,     ///< -> Off (valves null at once)
  StartRun,   ///< Hold -> play `run` (faded in from hold), unless its ticket is stale
  Reset,      ///< clear the latched fault (valves stay null until Arm)
  KeepAlive,  ///< virtual time: keep ticking until tick `until_tick`
  SuspendIo,  ///< stop calling the backend (it is being reconfigured off the servo thread)
  ResumeIo,   ///< call it again
  OpenLoop,   ///< Hold -> one valve at `offset` for `ticks`, the rest null; then Hold
};

/// The stop and abort requests counted when a job was accepted. A run whose ticket is older
/// than the station's counters is refused (or, playing, stopped or aborted): a stop that was
/// acknowledged reaches every run of the job it was meant for, whenever that run starts.
struct RunTicket {
  std::uint64_t stops = 0;
  std::uint64_t aborts = 0;
};

struct StationCommand {
  StationCommandKind kind = StationCommandKind::Arm;
  PlayRun* run = nullptr;
  std::uint64_t until_tick = 0;
  // OpenLoop: the actuator (global index), its valve command, how long (fades included), and
  // the job's ticket (a stop or abort since refuses it, as it refuses a run).
  int actuator = -1;
  double offset = 0;
  std::int64_t ticks = 0;
  RunTicket ticket{};
};

/// How an open-loop valve offset went, from the station's own readings of that actuator.
/// Published whole; `serial` counts the offsets asked for (refused ones included).
struct OpenLoopRecord {
  enum class Outcome : std::uint8_t { Pending, Completed, Stopped, Aborted, Faulted, Refused };
  /// Why a completed offset ended: its time ran out, or (the redundant table fighting the one
  /// valve) the force fight or the actuator's load pressure reached half its trip limit; the
  /// polarity reads clearly by then, and the offset fades out before anything trips.
  enum class Ended : std::uint8_t { Time, ForceFight, LoadPressure };
  std::uint64_t serial = 0;
  Outcome outcome = Outcome::Pending;
  Ended ended = Ended::Time;
  int actuator = -1;
  double offset = 0;
  std::uint64_t start_tick = 0;
  std::uint64_t end_tick = 0;           ///< the tick the servo held again (or went off)
  double displacement_start_m = 0;      ///< the actuator's LVDT when the offset began
  double displacement_end_m = 0;        ///< and at its last open-loop tick
  double pressure_start_pa = 0;         ///< its load pressure, likewise
  double pressure_end_pa = 0;
  double max_internal_pressure_pa = 0;  ///< the force fight with the valves at null
};

/// What the servo thread latches (control/safety/fault_code.hpp: the names are a contract).
using FaultCode = control::safety::FaultCode;
using control::safety::fault_name;
using control::safety::SupplyStage;

/// A latched fault (or a warning) as status, events and the log report it: what tripped,
/// where, what was measured against which limit, when, and how the rig came to rest.
struct FaultRecord {
  control::safety::Trip trip;   ///< code None: nothing latched
  std::uint64_t tick = 0;       ///< servo tick it latched in
  double time_s = 0;            ///< rig time of that tick
  std::int64_t null_tick = -1;  ///< first tick all valve outputs were null (-1: not yet)
  std::int64_t rest_tick = -1;  ///< first tick of the table at rest after it (-1: not yet)
  /// A later trip whose action was stronger (a stop escalated to an abort, then to
  /// hydraulics off): its code, None if there was none. The record keeps the first cause.
  FaultCode escalated_by = FaultCode::None;
  /// In the event ring only: this record is the trip that escalated the latched fault
  /// `escalates` (its own code, action, evidence), not a new latch.
  FaultCode escalates = FaultCode::None;
  /// Evaluated every tick: what tripped still fails now; `reset` is refused while it does.
  bool cause_present = false;
};

/// One tick as recorded for monitors and recorders (floats keep the ring small).
struct SampleRecord {
  std::uint64_t tick = 0;
  double time_s = 0;
  std::uint32_t run_id = 0;     ///< 0: no run
  std::int64_t run_index = -1;  ///< sample index within the run
  std::uint8_t servo_mode = 0;
  std::uint8_t fault = 0;
  float supply_pressure_pa = 0;
  std::array<float, hal::kMaxActuators> displacement_m{};
  std::array<float, hal::kMaxActuators> pressure_pa{};
  std::array<float, hal::kMaxActuators> acceleration_g{};
  std::array<float, hal::kMaxActuators> valve{};
  std::array<float, kMaxChannels> drive_m{};     ///< reference followed (after fades)
  std::array<float, kMaxChannels> feedback_m{};  ///< measured table DOF displacement
  std::array<float, kMaxChannels> response_g{};  ///< measured table DOF acceleration
};

}  // namespace shake::daemon
