// The real ServoStation ticked on the test thread over a private simulated rig, with the
// plant's truth at hand between ticks (which actuator went how far, at what speed). The same
// tick body the RT runner calls, commands through the same ring; only the thread is the
// test's, so that a test can see every tick (RigSession's station runs on its own thread).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>

#include "daemon/station/play_run.hpp"
#include "daemon/station/servo_station.hpp"
#include "hal/sim_backend.hpp"
#include "plant_sim/rig_model.hpp"

namespace shake::test {

class StationRig {
 public:
  explicit StationRig(const config::RigConfig& rig) : rig_(rig) {
    if (auto e = backend_.configure(rig_)) throw std::runtime_error(*e);
    station_ = std::make_unique<daemon::ServoStation>(rig_, backend_, /*virtual_time=*/false);
    if (auto e = backend_.activate()) throw std::runtime_error(*e);
  }

  /// One servo tick; `observe` then sees the plant after it.
  void tick() {
    daemon::rt::TickInfo info;
    info.tick = tick_;
    info.period_index = tick_;
    (*station_)(info);
    ++tick_;
    track_truth();
  }
  void run(double seconds) {
    const auto n = static_cast<long>(std::lround(seconds * rig_.fs_hz));
    for (long i = 0; i < n; ++i) tick();
  }
  /// Ticks until `done()` or `seconds` have passed; true if done.
  bool run_until(double seconds, const std::function<bool()>& done) {
    const auto n = static_cast<long>(std::lround(seconds * rig_.fs_hz));
    for (long i = 0; i < n && !done(); ++i) tick();
    return done();
  }
  void post(daemon::StationCommandKind kind) {
    daemon::StationCommand c;
    c.kind = kind;
    ASSERT_TRUE(station_->post(c));
    tick();  // commands take effect at the start of the next tick
  }
  /// RigSession::hydraulics_on's sequence: low stage, dwell, arm, high stage.
  void hydraulics_on() {
    const auto& h = rig_.hydraulics;
    backend_.set_supply_pressure_target(h.low_pressure_pa);
    run(h.pressure_ramp_s + h.low_to_high_delay_s);
    post(daemon::StationCommandKind::Arm);
    backend_.set_supply_pressure_target(h.supply_pressure_pa);
    run(1.5 * h.pressure_ramp_s);
  }
  /// RigSession::hydraulics_off's sequence: valves to null, then the pressure off.
  void hydraulics_off() {
    post(daemon::StationCommandKind::Disarm);
    backend_.set_supply_pressure_target(0);
    run(1.5 * rig_.hydraulics.pressure_ramp_s);
  }
  /// RigSession::reset's sequence: hydraulics off, then the reset command.
  void reset() {
    hydraulics_off();
    post(daemon::StationCommandKind::Reset);
  }
  /// Ticks until the plant (truth) has had every actuator below `v` for `seconds`.
  bool run_until_at_rest(double limit_s, double v = 0.01, double seconds = 0.1) {
    const auto need = static_cast<long>(std::lround(seconds * rig_.fs_hz));
    long slow = 0;
    return run_until(limit_s, [&] {
      slow = fastest_actuator() < v ? slow + 1 : 0;
      return slow >= need;
    });
  }
  /// Starts `run` (the station plays it from the next tick).
  void start(daemon::PlayRun& run) {
    daemon::StationCommand c;
    c.kind = daemon::StationCommandKind::StartRun;
    c.run = &run;
    ASSERT_TRUE(station_->post(c));
    tick();
  }
  /// Plays `run` to its end (and the fade back to hold).
  daemon::RunOutcome play(daemon::PlayRun& run) {
    start(run);
    return finish(run);
  }
  /// Ticks a started `run` to its end (and the fade back to hold).
  daemon::RunOutcome finish(daemon::PlayRun& run) {
    while (!run.finished()) tick();
    run_until(rig_.servo.arm_ramp_s + 0.5, [&] {
      const auto m = station_->status().servo_mode;
      return m == control::servo::ServoMode::Hold || m == control::servo::ServoMode::Off;
    });
    return run.outcome.load();
  }

  [[nodiscard]] daemon::StationStatus status() const { return station_->status(); }
  [[nodiscard]] daemon::ServoStation& station() { return *station_; }
  [[nodiscard]] hal::SimBackend& backend() { return backend_; }
  [[nodiscard]] plant::Plant& plant() { return *backend_.plant(); }
  [[nodiscard]] const config::RigConfig& rig() const { return rig_; }
  [[nodiscard]] double time_s() { return plant().time_s(); }
  [[nodiscard]] std::uint64_t ticks() const { return tick_; }

  /// Truth since construction: the furthest any actuator went past its half stroke (m, <= 0
  /// when every actuator stayed inside), and the fastest actuator now.
  [[nodiscard]] double worst_overtravel() const { return worst_overtravel_; }
  [[nodiscard]] double fastest_actuator() {
    double v = 0;
    for (int i = 0; i < plant().actuator_count(); ++i)
      v = std::max(v, std::abs(plant::actuator_velocity(plant().params(), plant().state(), i)));
    return v;
  }
  [[nodiscard]] double elongation(int i) { return plant().elongation(i); }

 private:
  void track_truth() {
    auto& p = plant();
    int i = 0;
    for (const auto& t : rig_.tables) {
      for (const auto& a : t.actuators) {
        worst_overtravel_ = std::max(worst_overtravel_, std::abs(p.elongation(i)) - a.stroke_m / 2);
        ++i;
      }
    }
  }

  config::RigConfig rig_;
  hal::SimBackend backend_;
  std::unique_ptr<daemon::ServoStation> station_;
  std::uint64_t tick_ = 0;
  double worst_overtravel_ = -1.0;
};

}  // namespace shake::test
