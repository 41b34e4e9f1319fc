// The real servo tick: ServoStation itself, ticked on the test thread over the simulated rig,
// every path of it under the no-allocation guard: arming, runs that play, stop and abort
// requests (also ones that arrive before the run they are meant for), gain changes, a full
// command ring and a full sample ring, and each fault it latches.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "daemon/station/servo_station.hpp"
#include "hal/sim_backend.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::daemon::servo_station_test {
namespace {

using control::servo::ServoMode;

/// A drive of `seconds` moving X1 by a slow sine of `amplitude_m`.
Eigen::MatrixXd sine_drive(const config::RigConfig& rig, double seconds, double amplitude_m) {
  const auto n = static_cast<Eigen::Index>(seconds * rig.fs_hz);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(rig.channels.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    d(i, 0) = amplitude_m * std::sin(2 * M_PI * 1.0 * static_cast<double>(i) / rig.fs_hz);
  }
  return d;
}

class Station : public ::testing::Test {
 protected:
  explicit Station(config::RigConfig r = test::shipped_rig("sim-bare.yaml")) : rig_(std::move(r)) {
    EXPECT_FALSE(backend_.configure(rig_).has_value());
    EXPECT_FALSE(backend_.activate().has_value());
    station_ = std::make_unique<ServoStation>(rig_, backend_, /*virtual_time=*/false);
  }
  void tick(int n, bool deadline_fault = false) {
    for (int i = 0; i < n; ++i) {
      rt::TickInfo info;
      info.tick = ticks_++;
      info.period_index = info.tick;
      info.faulted = deadline_fault;
      (*station_)(info);
    }
  }
  void post(StationCommandKind kind, PlayRun* run = nullptr) {
    StationCommand c{kind};
    c.run = run;
    ASSERT_TRUE(station_->post(c));
  }
  /// Supply up, servo holding (what `hydraulics on` does, without its waits).
  void pressurise() {
    backend_.set_supply_pressure_target(rig_.hydraulics.supply_pressure_pa);
    tick(1500);
    post(StationCommandKind::Arm);
    tick(500);
    ASSERT_EQ(station_->status().servo_mode, ServoMode::Hold);
  }
  /// A run whose job was accepted now, or (`ticket`) after the requests it names.
  std::unique_ptr<PlayRun> make_run(double seconds, std::optional<RunTicket> ticket = {}) {
    return std::make_unique<PlayRun>(next_id_++, RunKind::Play, sine_drive(rig_, seconds, 0.005),
                                     rig_, ticket.value_or(station_->ticket()));
  }
  void drain_samples() {
    rt::Sequenced<SampleRecord> r;
    while (station_->samples().pop(r)) {
    }
  }

  config::RigConfig rig_;
  hal::SimBackend backend_;
  std::unique_ptr<ServoStation> station_;
  std::uint64_t ticks_ = 0;
  std::uint32_t next_id_ = 1;
};

TEST_F(Station, PlayStopAbortGainsAndFullRingsAllocateNothing) {
  pressurise();
  auto played = make_run(1.0);
  auto stopped = make_run(5.0);
  auto aborted = make_run(5.0, RunTicket{1, 0});  // its job is accepted after the stop
  const control::servo::ServoGains gains = control::servo::ServoGains::from_config(rig_.servo);
  {
    test::NoAllocGuard guard("the real servo tick through every command");
    post(StationCommandKind::StartRun, played.get());
    tick(1100);  // plays to its end, then fades back to hold
    tick(static_cast<int>(rig_.servo.arm_ramp_s * rig_.fs_hz) + 50);
    post(StationCommandKind::StartRun, stopped.get());
    tick(1500);
    station_->request_stop();
    tick(static_cast<int>(rig_.servo.arm_ramp_s * rig_.fs_hz) + 50);
    for (int i = 0; i < 20 && station_->offer_gains(gains); ++i) {
    }
    EXPECT_FALSE(station_->offer_gains(gains)) << "the gains mailbox holds 8";
    tick(2);
    post(StationCommandKind::StartRun, aborted.get());
    tick(1200);
    station_->request_abort();
    tick(100);
    StationCommand keep{StationCommandKind::KeepAlive};
    int queued = 0;
    while (station_->post(keep)) ++queued;  // a command burst: the ring fills, nothing waits
    EXPECT_GE(queued, 60);
    tick(2);
    tick(9000);  // nobody drains the sample ring: it drops records, the tick goes on
  }
  EXPECT_EQ(played->outcome.load(), RunOutcome::Completed);
  EXPECT_EQ(played->progress.load(), played->samples());
  EXPECT_EQ(stopped->outcome.load(), RunOutcome::Stopped);
  EXPECT_LT(stopped->progress.load(), stopped->samples());
  EXPECT_EQ(aborted->outcome.load(), RunOutcome::Aborted);
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Off);
  EXPECT_EQ(station_->status().fault, FaultCode::None);
  EXPECT_GT(station_->samples().overruns(), 0u);
}

TEST_F(Station, AStopAcknowledgedBeforeARunStartsReachesThatRun) {
  pressurise();
  // The job took its ticket when it was accepted; the stop came before its run was posted
  // (between the job's checks and the servo thread accepting the run).
  auto run = make_run(5.0);
  station_->request_stop();
  tick(5);
  post(StationCommandKind::StartRun, run.get());
  tick(5);
  EXPECT_EQ(run->outcome.load(), RunOutcome::Stopped);
  EXPECT_EQ(run->progress.load(), 0) << "not a sample of it played";
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Hold);
  // An abort the same way, for the job after: its run is aborted, the servo ramps to off.
  auto next = make_run(5.0);
  station_->request_abort();
  post(StationCommandKind::StartRun, next.get());
  tick(100);
  EXPECT_EQ(next->outcome.load(), RunOutcome::Aborted);
  EXPECT_EQ(next->progress.load(), 0);
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Off);
  // A run whose ticket is current plays.
  post(StationCommandKind::Arm);
  tick(10);
  auto fresh = make_run(0.5);
  post(StationCommandKind::StartRun, fresh.get());
  tick(600);
  EXPECT_EQ(fresh->outcome.load(), RunOutcome::Completed);
}

TEST_F(Station, RequestsThatFindNothingToStopChangeNothing) {
  station_->request_stop();
  station_->request_abort();
  tick(10);
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Off);
  pressurise();
  station_->request_stop();  // holding, no run: the table stays held
  tick(10);
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Hold);
}

TEST_F(Station, TheDeadlineAndAControlLawGoneNonFiniteLatchWithoutAllocating) {
  pressurise();
  auto run = make_run(5.0);
  control::servo::ServoGains bad = control::servo::ServoGains::from_config(rig_.servo);
  bad.dof[0].kp = std::numeric_limits<double>::quiet_NaN();
  {
    test::NoAllocGuard guard("faults on the real tick");
    post(StationCommandKind::StartRun, run.get());
    tick(200);
    ASSERT_TRUE(station_->offer_gains(bad));
    tick(2);
    EXPECT_EQ(station_->status().fault, FaultCode::ControlInvalid);
    EXPECT_EQ(run->outcome.load(), RunOutcome::Faulted);
    post(StationCommandKind::Reset);
    tick(2, /*deadline_fault=*/true);
    EXPECT_EQ(station_->status().fault, FaultCode::Deadline);
  }
  EXPECT_EQ(station_->status().servo_mode, ServoMode::Off);
}

class StationWithFault : public Station {
 protected:
  static config::RigConfig with_fault(config::FaultEvent f) {
    auto rig = test::shipped_rig("sim-bare.yaml");
    if (!f.actuator.empty()) f.actuator_index = rig.actuator_index(f.actuator);
    rig.backend.sim.faults.push_back(f);
    return rig;
  }
  explicit StationWithFault(config::FaultEvent f) : Station(with_fault(std::move(f))) {}
};

config::FaultEvent nan_lvdt() {
  config::FaultEvent f;
  f.time_s = 2.5;
  f.kind = config::FaultKind::SensorDropout;
  f.actuator = "T1_X1";
  f.sensor = config::SensorKind::Displacement;
  f.mode = config::DropoutMode::NaN;
  return f;
}

class StationNanSensor : public StationWithFault {
 protected:
  StationNanSensor() : StationWithFault(nan_lvdt()) {}
};

TEST_F(StationNanSensor, ASensorFaultDuringARunLatchesAndNullsTheValvesWithoutAllocating) {
  pressurise();
  auto run = make_run(5.0);
  {
    test::NoAllocGuard guard("a NaN reading during a run");
    post(StationCommandKind::StartRun, run.get());
    tick(1000);
  }
  const StationStatus s = station_->status();
  EXPECT_EQ(s.fault, FaultCode::SensorInvalid);
  EXPECT_EQ(s.fault_actuator, rig_.actuator_index("T1_X1"));
  EXPECT_EQ(s.servo_mode, ServoMode::Off);
  EXPECT_EQ(run->outcome.load(), RunOutcome::Faulted);
  EXPECT_GT(run->progress.load(), 0) << "the samples up to the fault are in the run's record";
}

}  // namespace
}  // namespace shake::daemon::servo_station_test
