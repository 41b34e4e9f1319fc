// One table run handed to the servo thread: an immutable drive and its preallocated record.
//
// The learning thread builds it completely (drive checked against the limits, response
// buffers allocated), then publishes it to the RT thread with a command. The RT thread is the
// only writer of the response buffers; it publishes how many samples are valid through
// `progress` (release) and the end of the run through `outcome`. The learning thread owns the
// object and frees it only after the outcome is final.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "control/servo/drive_buffer.hpp"
#include "control/servo/run_kind.hpp"
#include "daemon/station/station_types.hpp"

namespace shake::daemon {

using control::RunKind;

enum class RunOutcome : std::uint8_t { Pending, Completed, Stopped, Aborted, Faulted };
const char* run_outcome_name(RunOutcome o);

/// What the actuators did during a run (config `recording`), every `every`-th sample, in
/// floats (a 16-bit ADC resolves 256 times less). Empty when not recorded.
struct ActuatorRecord {
  /// Rows in C order, as the run file stores them (written without a copy).
  using Rows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int every = 1;
  Rows displacement_m;  ///< rows x actuators: measured stroke
  /// rows x (6 x tables): the DOF reference each table's servo followed (q_ref, after the
  /// fades), which the servo thread copies.
  Rows reference_dof;
  /// rows x actuators: the strokes it asked for, J q_ref, filled from reference_dof off the
  /// servo thread once the run ended (fill_actuator_command).
  Rows command_m;
  Rows load_pressure_pa;    ///< measured load pressure
  Rows valve;               ///< valve command, -1..1 of rated flow
  Rows supply_pressure_pa;  ///< rows x 1
  /// Rows for `samples` at `every` for `actuators` on `tables` (0 actuators: nothing).
  explicit ActuatorRecord(Eigen::Index samples = 0, int actuators = 0, int tables = 0,
                          int every = 1);
  [[nodiscard]] Eigen::Index rows() const { return displacement_m.rows(); }
  /// The rows that `samples` recorded samples filled.
  [[nodiscard]] Eigen::Index rows_for(std::int64_t samples) const {
    return std::min<Eigen::Index>(rows(), (samples + every - 1) / every);
  }
};

/// Fills rec.command_m's first `rows` rows with the strokes the servo asked of each actuator:
/// J q_ref of each table of `rig`, as the estimator reads strokes (q = P l). Not for the servo
/// thread (it runs once a run ended, into the buffer allocated with the run).
void fill_actuator_command(ActuatorRecord& rec, const config::RigConfig& rig, Eigen::Index rows);

struct PlayRun {
  PlayRun(std::uint32_t run_id, RunKind run_kind, Eigen::MatrixXd drive_m,
          const config::RigConfig& rig, RunTicket run_ticket = {});

  const std::uint32_t id;
  const RunKind kind;
  const RunTicket ticket;         ///< the job's: a stop or abort since then refuses the run
  const Eigen::MatrixXd drive_m;  ///< samples x channels, as played
  const control::servo::DriveBuffer drive;  ///< the same, per table DOF, with derivatives
  Eigen::MatrixXd response_g;               ///< samples x channels: table acceleration, g
  Eigen::MatrixXd feedback_m;               ///< samples x channels: table displacement, m
  ActuatorRecord actuators;                 ///< every actuator (config `recording`)
  std::atomic<std::int64_t> progress{0};    ///< samples recorded so far
  std::atomic<RunOutcome> outcome{RunOutcome::Pending};

  [[nodiscard]] std::int64_t samples() const { return drive.samples(); }
  [[nodiscard]] bool finished() const {
    return outcome.load(std::memory_order_acquire) != RunOutcome::Pending;
  }
};

}  // namespace shake::daemon
