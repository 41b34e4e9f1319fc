// The drive/hold controller alone (daemon/station/drive_hold_controller.hpp), over the
// simulated rig without the station: arming, a run played to its end and back to hold, a stop
// that fades the drive out under it, an abort's ramp, the trips, the refusals; and every path
// of its tick under the no-allocation guard.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "controller_rig.hpp"
#include "daemon/station/drive_hold_controller.hpp"
#include "daemon/station/play_run.hpp"
#include "support/no_alloc_guard.hpp"
#include "support/shipped_rig.hpp"

namespace shake::test::drive_hold_controller_test {
namespace {

using config::TripAction;
using control::servo::ServoMode;
using daemon::DriveHoldController;
using daemon::FaultCode;
using daemon::PlayRun;
using daemon::RunOutcome;

/// A drive of `seconds` moving X1 by a 1 Hz sine of `amplitude_m`.
Eigen::MatrixXd sine_drive(const config::RigConfig& rig, double seconds, double amplitude_m) {
  const auto n = static_cast<Eigen::Index>(seconds * rig.fs_hz);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(rig.channels.size()));
  for (Eigen::Index i = 0; i < n; ++i)
    d(i, 0) = amplitude_m * std::sin(2 * std::numbers::pi * static_cast<double>(i) / rig.fs_hz);
  return d;
}

class DriveHold : public ::testing::Test {
 protected:
  DriveHold() : r_(shipped_rig("sim-bare.yaml")), drive_(r_.rig(), r_.law(), r_.safety()) {}

  /// Supply up with the law off, then armed: holding.
  void pressurise() {
    r_.backend().set_supply_pressure_target(r_.rig().hydraulics.supply_pressure_pa);
    r_.run(drive_, 1.5);
    ASSERT_EQ(r_.law().mode(), ServoMode::Off);
    drive_.arm();
    ASSERT_EQ(r_.law().mode(), ServoMode::Hold);
    r_.run(drive_, 0.5);
  }
  PlayRun make_run(double seconds, double amplitude_m = 0.005) {
    return PlayRun(next_id_++, daemon::RunKind::Play, sine_drive(r_.rig(), seconds, amplitude_m),
                   r_.rig());
  }
  /// Whole ticks until `run` has ended (at most its length and a second).
  void finish(const PlayRun& run) {
    for (long i = 0; i < run.samples() + 1000 && !run.finished(); ++i) r_.step(drive_);
  }
  [[nodiscard]] long ramp_ticks() const {
    return std::lround(r_.rig().servo.arm_ramp_s * r_.rig().fs_hz);
  }
  [[nodiscard]] bool valves_null() {
    const auto v = r_.valve();
    return std::all_of(v.begin(), v.end(), [](double u) { return u == 0.0; });
  }

  ControllerRig r_;
  DriveHoldController drive_;
  std::uint32_t next_id_ = 1;
};

TEST_F(DriveHold, PlaysARunToItsEndRecordingWhatTheTableDidThenFadesBackToHold) {
  pressurise();
  PlayRun run = make_run(3.0);
  ASSERT_TRUE(drive_.start(run));
  EXPECT_EQ(r_.law().mode(), ServoMode::Drive);
  EXPECT_EQ(drive_.run(), &run);
  finish(run);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Completed);
  EXPECT_EQ(run.progress.load(), run.samples()) << "every sample recorded";
  EXPECT_EQ(drive_.run(), nullptr) << "let go of at its end";
  EXPECT_EQ(drive_.run_index(), run.samples());
  EXPECT_EQ(r_.law().mode(), ServoMode::FadeOut) << "the last sample fades out to hold";
  r_.run(drive_, r_.rig().servo.arm_ramp_s);
  EXPECT_EQ(r_.law().mode(), ServoMode::Hold);
  // The record is the table's: after the fade-in, X followed the 5 mm sine it was driven by.
  double worst = 0, peak = 0;
  for (Eigen::Index i = ramp_ticks(); i < run.samples(); ++i) {
    worst = std::max(worst, std::abs(run.feedback_m(i, 0) - run.drive_m(i, 0)));
    peak = std::max(peak, std::abs(run.feedback_m(i, 0)));
  }
  std::printf("tracking error %.3f mm, peak %.3f mm\n", worst * 1e3, peak * 1e3);
  EXPECT_GT(peak, 4.5e-3) << "the drive was played";
  EXPECT_LT(worst, 0.5e-3) << "and followed";
}

TEST_F(DriveHold, AStopFadesTheDriveOutUnderTheRunWhichEndsStoppedBackAtHold) {
  pressurise();
  PlayRun run = make_run(5.0);
  ASSERT_TRUE(drive_.start(run));
  r_.run(drive_, 1.5);
  const std::int64_t at_stop = run.progress.load();
  drive_.stop();
  EXPECT_EQ(r_.law().mode(), ServoMode::FadeOut);
  finish(run);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Stopped);
  EXPECT_EQ(run.progress.load(), at_stop + ramp_ticks())
      << "the drive plays on for the whole fade, and the run ends as it is back at hold";
  EXPECT_EQ(r_.law().mode(), ServoMode::Hold);
  drive_.stop();  // nothing left to stop: the table stays held
  EXPECT_EQ(r_.law().mode(), ServoMode::Hold);
}

TEST_F(DriveHold, AnAbortRampsTheLastCommandsToNullAndADisarmLetsTheRampFinish) {
  pressurise();
  PlayRun run = make_run(5.0, 0.02);
  ASSERT_TRUE(drive_.start(run));
  r_.run(drive_, 1.5);  // at the sine's fastest: the valves well open
  const std::vector<double> before(r_.valve().begin(), r_.valve().end());
  // The valve open widest: its ramp is followed.
  const auto w = static_cast<std::size_t>(
      std::max_element(before.begin(), before.end(),
                       [](double a, double b) { return std::abs(a) < std::abs(b); }) -
      before.begin());
  const double open = std::abs(before[w]);
  ASSERT_GT(open, 0.01);
  drive_.abort();
  EXPECT_EQ(run.outcome.load(), RunOutcome::Aborted);
  EXPECT_EQ(drive_.run(), nullptr);
  EXPECT_EQ(r_.law().mode(), ServoMode::Abort);
  r_.step(drive_);
  for (std::size_t i = 0; i < before.size(); ++i)
    EXPECT_EQ(r_.valve()[i], before[i]) << "bumpless: the ramp starts from the last command";
  drive_.disarm();  // `abort` then `hydraulics off`: the ramp is not cut short
  EXPECT_EQ(r_.law().mode(), ServoMode::Abort);
  const auto ramp = std::lround(control::servo::ServoController::kAbortRampS * r_.rig().fs_hz);
  double last = open;
  long ticks = 1;
  for (; ticks < 2 * ramp && r_.law().mode() == ServoMode::Abort; ++ticks) {
    r_.step(drive_);
    EXPECT_LE(std::abs(r_.valve()[w]), last) << "tick " << ticks << " of the ramp";
    last = std::abs(r_.valve()[w]);
  }
  EXPECT_EQ(ticks, ramp) << "null after kAbortRampS";
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  r_.step(drive_);
  EXPECT_TRUE(valves_null());
}

TEST_F(DriveHold, ATripThatNullsEndsTheRunFaultedAndTheValvesNullInThatTick) {
  pressurise();
  PlayRun run = make_run(5.0);
  ASSERT_TRUE(drive_.start(run));
  r_.run(drive_, 1.0);
  ASSERT_FALSE(valves_null());
  ASSERT_EQ(r_.safety().latch(FaultCode::Deadline, -1, r_.ticks(), 0.0), TripAction::Abort);
  drive_.trip(TripAction::Abort);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Faulted);
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  r_.step(drive_);
  EXPECT_TRUE(valves_null());
  // Latched: no arming, no run.
  drive_.arm();
  EXPECT_EQ(r_.law().mode(), ServoMode::Off);
  PlayRun next = make_run(1.0);
  EXPECT_FALSE(drive_.start(next));
  r_.safety().reset({});
  drive_.arm();
  EXPECT_EQ(r_.law().mode(), ServoMode::Hold) << "armed again once the fault is reset";
}

TEST_F(DriveHold, AStopTripFadesTheRunToHoldAndItEndsFaulted) {
  pressurise();
  PlayRun run = make_run(5.0);
  ASSERT_TRUE(drive_.start(run));
  r_.run(drive_, 1.0);
  control::safety::Trip stop;
  stop.code = FaultCode::LimitVelocity;
  stop.action = TripAction::Stop;
  ASSERT_EQ(r_.safety().latch(stop, r_.ticks(), 0.0), TripAction::Stop);
  drive_.trip(TripAction::Stop);
  EXPECT_EQ(r_.law().mode(), ServoMode::FadeOut);
  EXPECT_EQ(drive_.run(), &run) << "the run plays on through the fade";
  finish(run);
  EXPECT_EQ(run.outcome.load(), RunOutcome::Faulted);
  EXPECT_EQ(r_.law().mode(), ServoMode::Hold) << "closed loop, held";
}

TEST_F(DriveHold, ARunIsRefusedUnlessTheTableHoldsWithoutARunOrAFault) {
  PlayRun early = make_run(1.0);
  r_.run(drive_, 0.1);
  EXPECT_FALSE(drive_.start(early)) << "off";
  pressurise();
  PlayRun first = make_run(2.0);
  PlayRun second = make_run(2.0);
  ASSERT_TRUE(drive_.start(first));
  r_.step(drive_);
  EXPECT_FALSE(drive_.start(second)) << "a run plays";
  EXPECT_EQ(drive_.run(), &first);
  drive_.disarm();
  EXPECT_EQ(first.outcome.load(), RunOutcome::Aborted);
  EXPECT_EQ(r_.law().mode(), ServoMode::Off) << "null at once";
  r_.step(drive_);
  EXPECT_TRUE(valves_null());
  EXPECT_EQ(second.outcome.load(), RunOutcome::Pending) << "the station stores a refusal";
}

TEST(DriveHoldNoAlloc, EveryPathOfItsTickAllocatesNothing) {
  ControllerRig r(shipped_rig("sim-bare.yaml"));
  DriveHoldController drive(r.rig(), r.law(), r.safety());
  const auto& rig = r.rig();
  PlayRun played(1, daemon::RunKind::Play, sine_drive(rig, 1.0, 0.005), rig);
  PlayRun stopped(2, daemon::RunKind::Play, sine_drive(rig, 3.0, 0.005), rig);
  PlayRun aborted(3, daemon::RunKind::Play, sine_drive(rig, 3.0, 0.005), rig);
  PlayRun faulted(4, daemon::RunKind::Play, sine_drive(rig, 3.0, 0.005), rig);
  control::safety::Trip stop;
  stop.code = FaultCode::LimitVelocity;
  stop.action = TripAction::Stop;
  long ticks = 0;
  const auto run = [&](double seconds) {
    const auto n = std::lround(seconds * rig.fs_hz);
    for (long i = 0; i < n; ++i, ++ticks) r.step(drive);
  };
  {
    NoAllocGuard guard("the drive/hold controller's ticks: arm, play, stop, abort, trips");
    r.backend().set_supply_pressure_target(rig.hydraulics.supply_pressure_pa);
    run(1.5);
    drive.arm();
    run(0.2);
    EXPECT_TRUE(drive.start(played));
    run(1.0 + rig.servo.arm_ramp_s + 0.05);
    EXPECT_TRUE(drive.start(stopped));
    run(1.0);
    drive.stop();
    run(rig.servo.arm_ramp_s + 0.05);
    EXPECT_TRUE(drive.start(aborted));
    run(1.0);
    drive.abort();
    run(0.1);
    drive.arm();
    run(0.2);
    EXPECT_TRUE(drive.start(faulted));
    run(0.5);
    EXPECT_EQ(r.safety().latch(stop, r.ticks(), 0.0), TripAction::Stop);
    drive.trip(TripAction::Stop);
    run(0.1);
    EXPECT_EQ(r.safety().latch(FaultCode::Deadline, -1, r.ticks(), 0.0), TripAction::Abort);
    drive.trip(TripAction::Abort);
    run(0.1);
  }
  EXPECT_GT(ticks, 5000);
  EXPECT_EQ(played.outcome.load(), RunOutcome::Completed);
  EXPECT_EQ(stopped.outcome.load(), RunOutcome::Stopped);
  EXPECT_EQ(aborted.outcome.load(), RunOutcome::Aborted);
  EXPECT_EQ(faulted.outcome.load(), RunOutcome::Faulted);
  EXPECT_EQ(r.law().mode(), ServoMode::Off);
}

}  // namespace
}  // namespace shake::test::drive_hold_controller_test
