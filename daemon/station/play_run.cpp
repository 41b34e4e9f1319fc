#include "daemon/station/play_run.hpp"

#include "control/servo/table_kinematics.hpp"

namespace shake::daemon {

const char* run_outcome_name(RunOutcome o) {
  switch (o) {
    case RunOutcome::Pending:
      return "pending";
    case RunOutcome::Completed:
      return "completed";
    case RunOutcome::Stopped:
      return "stopped";
    case RunOutcome::Aborted:
      return "aborted";
    case RunOutcome::Faulted:
      return "fault";
  }
  return "?";
}

ActuatorRecord::ActuatorRecord(Eigen::Index samples, int actuators, int tables, int every_n)
    : every(std::max(every_n, 1)) {
  const Eigen::Index rows = actuators > 0 ? (samples + every - 1) / every : 0;
  displacement_m = Rows::Zero(rows, actuators);
  reference_dof = Rows::Zero(rows, 6 * static_cast<Eigen::Index>(tables));
  command_m = displacement_m;
  load_pressure_pa = displacement_m;
  valve = displacement_m;
  supply_pressure_pa = Rows::Zero(rows, 1);
}

void fill_actuator_command(ActuatorRecord& rec, const config::RigConfig& rig, Eigen::Index rows) {
  rows = std::min(rows, rec.rows());
  Eigen::Index first = 0;
  for (std::size_t t = 0; t < rig.tables.size(); ++t) {
    const auto k = control::servo::TableKinematics::from_config(rig.tables[t]);
    const auto dof = static_cast<Eigen::Index>(6 * t);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const control::servo::Vector6 q = rec.reference_dof.row(r).segment(dof, 6).cast<double>();
      rec.command_m.row(r).segment(first, k.actuators) = (k.jacobian * q).cast<float>().transpose();
    }
    first += k.actuators;
  }
}

PlayRun::PlayRun(std::uint32_t run_id, RunKind run_kind, Eigen::MatrixXd drive_signal,
                 const config::RigConfig& rig, RunTicket run_ticket)
    : id(run_id),
      kind(run_kind),
      ticket(run_ticket),
      drive_m(std::move(drive_signal)),
      drive(drive_m, rig.channels, static_cast<int>(rig.tables.size()), rig.fs_hz),
      response_g(Eigen::MatrixXd::Zero(drive_m.rows(), drive_m.cols())),
      feedback_m(Eigen::MatrixXd::Zero(drive_m.rows(), drive_m.cols())),
      actuators(drive_m.rows(), rig.recording.actuator_signals ? rig.actuator_count() : 0,
                static_cast<int>(rig.tables.size()), rig.recording.actuator_every) {}

}  // namespace shake::daemon
