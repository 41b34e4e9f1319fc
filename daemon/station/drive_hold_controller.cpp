#include "daemon/station/drive_hold_controller.hpp"

#include <algorithm>

namespace shake::daemon {

using config::TripAction;
using control::servo::ServoMode;

DriveHoldController::DriveHoldController(const config::RigConfig& rig,
                                         control::servo::ServoController& law,
                                         const SafetySupervisor& safety)
    : law_(law), safety_(safety), channels_(ChannelMap::from_config(rig)) {}

void DriveHoldController::arm() noexcept {
  if (!safety_.latched() && law_.mode() == ServoMode::Off) law_.arm();
}

bool DriveHoldController::start(PlayRun& run) noexcept {
  if (run_ != nullptr || safety_.latched() || law_.mode() != ServoMode::Hold) return false;
  run_ = &run;
  run_index_ = 0;
  law_.start_drive();
  return true;
}

void DriveHoldController::stop() noexcept {
  // The drive keeps playing while the law fades it back to hold (record() ends the run then):
  // dropping it at once would freeze the command mid-motion and feed forward one sample's
  // velocity and acceleration for the whole fade.
  if (run_ != nullptr && law_.mode() == ServoMode::Drive) law_.fade_out();
}

void DriveHoldController::abort() noexcept {
  if (run_ != nullptr) end_run(RunOutcome::Aborted);
  // From Off there is nothing to ramp; a second abort does not restart the ramp.
  if (law_.mode() != ServoMode::Off && law_.mode() != ServoMode::Abort) law_.abort();
}

void DriveHoldController::disarm() noexcept {
  if (run_ != nullptr) end_run(RunOutcome::Aborted);
  // An abort ramp in progress finishes (50 ms, to Off): `abort` then `hydraulics off` must not
  // snap the valves shut. Faults that need null at once disarm directly (trip()).
  if (law_.mode() != ServoMode::Abort) law_.disarm();
}

void DriveHoldController::trip(TripAction action) noexcept {
  if (action == TripAction::Stop) {
    // Fade to hold in closed loop; a run plays on through the fade and ends as Faulted.
    law_.fade_out();
    return;
  }
  if (run_ != nullptr) end_run(RunOutcome::Faulted);
  // The fastest safe stop: valve outputs null in this very tick (docs/safety.md, "The safety
  // monitor": it stops shorter than the 50 ms ramp or closed-loop braking on the simulated
  // rig).
  law_.disarm();
}

void DriveHoldController::tick(const control::servo::SensorView& sensors,
                               std::span<double> valve) noexcept {
  if (run_ != nullptr) run_->drive.command_at(run_index_, command_);
  law_.tick(sensors, command_, valve);
}

void DriveHoldController::end_run(RunOutcome outcome) noexcept {
  // A run that ends while a fault is latched (a stop trip fading it out) ends Faulted.
  if (safety_.latched()) outcome = RunOutcome::Faulted;
  run_->outcome.store(outcome, std::memory_order_release);
  run_ = nullptr;
}

bool DriveHoldController::stopping() const noexcept {
  // A run plays in Drive; only a stop fades it out (or leaves it in Hold once faded), since a
  // run that ends, aborts or faults is let go at once.
  const ServoMode m = law_.mode();
  return run_ != nullptr && (m == ServoMode::FadeOut || m == ServoMode::Hold);
}

void DriveHoldController::record_actuators(const control::servo::SensorView& sensors,
                                           std::span<const double> valve,
                                           double supply_pa) noexcept {
  ActuatorRecord& rec = run_->actuators;
  if (rec.rows() == 0 || run_index_ % rec.every != 0) return;
  const auto row = static_cast<Eigen::Index>(run_index_ / rec.every);
  if (row >= rec.rows()) return;
  // Copies only: the strokes the reference asks for (J q_ref) are computed off this thread.
  for (int t = 0; t < law_.tables(); ++t) {
    const auto& q_ref = law_.telemetry(t).q_ref;
    for (int d = 0; d < 6; ++d) rec.reference_dof(row, 6 * t + d) = static_cast<float>(q_ref(d));
  }
  const auto actuators = std::min(valve.size(), static_cast<std::size_t>(rec.valve.cols()));
  for (std::size_t a = 0; a < actuators; ++a) {
    const auto c = static_cast<Eigen::Index>(a);
    rec.displacement_m(row, c) = static_cast<float>(sensors.displacement_m[a]);
    rec.load_pressure_pa(row, c) = static_cast<float>(sensors.pressure_pa[a]);
    rec.valve(row, c) = static_cast<float>(valve[a]);
  }
  rec.supply_pressure_pa(row, 0) = static_cast<float>(supply_pa);
}

void DriveHoldController::record(const control::servo::SensorView& sensors,
                                 std::span<const double> valve, double supply_pa) noexcept {
  if (run_ == nullptr) return;
  record_actuators(sensors, valve, supply_pa);
  const auto i = static_cast<Eigen::Index>(run_index_);
  for (int c = 0; c < channels_.count; ++c) {
    const auto& tel = law_.telemetry(channels_.table[static_cast<std::size_t>(c)]);
    const int dof = channels_.dof[static_cast<std::size_t>(c)];
    run_->response_g(i, c) = tel.a(dof) * channels_.response_scale[static_cast<std::size_t>(c)];
    run_->feedback_m(i, c) = tel.q(dof);
  }
  ++run_index_;
  run_->progress.store(run_index_, std::memory_order_release);
  if (run_index_ >= run_->samples()) {
    const bool stopped = stopping();
    end_run(stopped ? RunOutcome::Stopped : RunOutcome::Completed);
    if (!stopped) law_.fade_out();
  } else if (stopping() && law_.mode() == ServoMode::Hold) {
    end_run(RunOutcome::Stopped);  // faded back to hold
  }
}

}  // namespace shake::daemon
