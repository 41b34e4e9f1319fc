// The servo thread on the simulated rig in virtual time: hydraulics, a play, stop, faults.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numbers>
#include <thread>
#include <vector>

#include "daemon/core/signal_select.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "sim_servo_loop.hpp"

namespace shake::daemon::rig_session_test {
namespace {

/// A sine with quiet ends on `channel` and `also` (-1: none).
Eigen::MatrixXd sine_drive(const config::RigConfig& rig, double seconds, double amp_m, double f_hz,
                           int channel, int also = -1) {
  const auto n = static_cast<Eigen::Index>(seconds * rig.fs_hz);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(rig.channels.size()));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rig.fs_hz;
    const double env = std::pow(std::sin(std::numbers::pi * t / seconds), 2);  // quiet ends
    d(i, channel) = amp_m * env * std::sin(2 * std::numbers::pi * f_hz * t);
    if (also >= 0) d(i, also) = d(i, channel);
  }
  return d;
}

/// Plays `run`, calls `action` once its progress reaches `at`, and returns the outcome and
/// every sample record of the play (drained while it plays: the ring holds only 8 s).
struct RecordedPlay {
  RunOutcome outcome = RunOutcome::Pending;
  std::vector<SampleRecord> records;
};
RecordedPlay play_recording(RigSession& session, PlayRun& run, std::int64_t at,
                            const std::function<void()>& action) {
  RecordedPlay out;
  std::atomic<bool> done{false};
  std::thread drain([&] {
    rt::Sequenced<SampleRecord> r;
    while (!done.load()) {
      while (session.samples().pop(r)) out.records.push_back(r.value);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    while (session.samples().pop(r)) out.records.push_back(r.value);
  });
  std::thread trigger([&] {
    while (run.progress.load() < at) std::this_thread::sleep_for(std::chrono::microseconds(100));
    action();
  });
  out.outcome = session.play(run);
  trigger.join();
  done = true;
  drain.join();
  return out;
}

TEST(RigSession, HydraulicsOnThenAPlayRecordsTheResponse) {
  const auto rig = test::shipped_rig();
  RigSession session(rig, /*virtual_time=*/true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  EXPECT_EQ(session.hydraulics(), HydraulicsState::High);
  EXPECT_GT(session.status().supply_pressure_pa, 0.95 * rig.hydraulics.supply_pressure_pa);
  EXPECT_EQ(session.status().servo_mode, control::servo::ServoMode::Hold);

  SessionPlayer player(session, session.ticket());
  const double amp = 0.01, f = 2.0;
  const Eigen::MatrixXd drive = sine_drive(rig, 4.0, amp, f, 0, 3);  // X1 and X2 in phase
  double last_progress = 0;
  const PlayResult r = player.play(RunKind::Play, drive, [&](double p) { last_progress = p; });
  ASSERT_EQ(r.outcome, RunOutcome::Completed);
  EXPECT_DOUBLE_EQ(last_progress, 1.0);
  EXPECT_EQ(r.samples_played, drive.rows());
  // The recorded displacement follows the drive; the acceleration is its second derivative.
  const double err = (r.feedback_m.col(0) - drive.col(0)).cwiseAbs().maxCoeff();
  EXPECT_LT(err, 0.1 * amp);
  // At the drive frequency the measured acceleration is -w^2 times the measured displacement.
  const double w = 2 * std::numbers::pi * f;
  std::complex<double> acc = 0, disp = 0;
  for (Eigen::Index i = 0; i < drive.rows(); ++i) {
    const std::complex<double> p = std::polar(1.0, -w * static_cast<double>(i) / rig.fs_hz);
    acc += r.response_g(i, 0) * rig.gravity_mps2 * p;
    disp += r.feedback_m(i, 0) * p;
  }
  EXPECT_NEAR(std::abs(acc / disp), w * w, 0.05 * w * w);
  EXPECT_NEAR(std::abs(std::arg(-acc / disp)), 0.0, 0.05);
  session.shutdown();
  EXPECT_EQ(session.status().servo_mode, control::servo::ServoMode::Off);
}

TEST(RigSession, ARollChannelRecordsItsAngularAccelerationInRadiansPerSecondSquared) {
  // sim-6dof.yaml's RX1 (table 1's roll) and the monitor's RX1.response: the second derivative
  // of the angle, in rad/s^2 and not divided by g as a translation's is.
  const auto rig = test::shipped_rig("sim-6dof.yaml");
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  SessionPlayer player(session, session.ticket());
  const double amp = 0.004, f = 1.0, w = 2 * std::numbers::pi * f;  // rad
  const int rx1 = 3;
  ASSERT_EQ(rig.channels[rx1].name, "RX1");
  const Eigen::MatrixXd drive = sine_drive(rig, 4.0, amp, f, rx1);
  const PlayResult r = player.play(RunKind::Play, drive, [](double) {});
  ASSERT_EQ(r.outcome, RunOutcome::Completed);
  // The table rolls (the shipped rotation loop, kp alone, follows 1 Hz at about 0.6).
  EXPECT_GT(r.feedback_m.col(rx1).cwiseAbs().maxCoeff(), 0.3 * amp);
  std::complex<double> acc = 0, angle = 0;
  for (Eigen::Index i = 0; i < drive.rows(); ++i) {
    const std::complex<double> p = std::polar(1.0, -w * static_cast<double>(i) / rig.fs_hz);
    acc += r.response_g(i, rx1) * p;
    angle += r.feedback_m(i, rx1) * p;
  }
  EXPECT_NEAR(std::abs(acc / angle), w * w, 0.05 * w * w);
  EXPECT_NEAR(std::abs(std::arg(-acc / angle)), 0.0, 0.05);
  // The translations stay near rest: a 0.4 m lever would give 0.006 g.
  EXPECT_LT(r.response_g.col(0).cwiseAbs().maxCoeff(), 0.05);
  session.shutdown();
}

TEST(RigSession, APlayRecordsEveryActuatorAtTheConfiguredThinning) {
  auto rig = test::shipped_rig();
  rig.recording.actuator_every = 2;
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  SessionPlayer player(session, session.ticket());
  const double amp = 0.01;
  const Eigen::MatrixXd drive = sine_drive(rig, 2.0, amp, 2.0, 0);
  const PlayResult r = player.play(RunKind::Play, drive, [](double) {});
  ASSERT_EQ(r.outcome, RunOutcome::Completed);
  const ActuatorRecord& a = r.actuators;
  ASSERT_EQ(a.every, 2);
  ASSERT_EQ(a.rows(), (drive.rows() + 1) / 2);
  ASSERT_EQ(a.displacement_m.cols(), rig.actuator_count());
  // The strokes follow the servo's command of them; the X drive moves the horizontal
  // actuators of table 1.
  // (Ranges: the hold pose is where the table settled, not zero.)
  const auto range = [](const Eigen::MatrixXf& m) {
    return (m.colwise().maxCoeff() - m.colwise().minCoeff()).maxCoeff();
  };
  const ActuatorRecord::Rows& command = a.command_m;  // filled once the run ended
  ASSERT_EQ(a.reference_dof.cols(), 12);
  const double follow = (a.displacement_m - command).cwiseAbs().maxCoeff();
  const double moved = range(command.leftCols(8));
  EXPECT_GT(moved, 0.3 * amp);
  EXPECT_LT(follow, 0.1 * moved);
  // Table 2's horizontal actuators stay put (its verticals rise from the hold's sag to the
  // drive's zero, as table 1's do).
  EXPECT_LT(range(command.rightCols(4)), 0.01 * moved);
  EXPECT_GT(a.valve.leftCols(8).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE(a.valve.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_GT(a.load_pressure_pa.cwiseAbs().maxCoeff(), 1e4) << "the actuators carry the table";
  EXPECT_GT(a.supply_pressure_pa.minCoeff(), 0.9 * rig.hydraulics.supply_pressure_pa);
  session.shutdown();

  rig.recording.actuator_signals = false;
  RigSession quiet(rig, true);
  ASSERT_TRUE(quiet.start().ok());
  ASSERT_EQ(quiet.hydraulics_on(quiet.ticket()).result, HydraulicsOn::Result::Reached);
  SessionPlayer p2(quiet, quiet.ticket());
  const PlayResult none = p2.play(RunKind::Play, drive, [](double) {});
  ASSERT_EQ(none.outcome, RunOutcome::Completed);
  EXPECT_EQ(none.actuators.rows(), 0) << "recording.actuator_signals: false keeps none";
  quiet.shutdown();
}

TEST(RigSession, AnIdleVirtualTimeDaemonDoesNotAdvanceTime) {
  RigSession session(test::shipped_rig(), true);
  ASSERT_TRUE(session.start().ok());
  const auto before = session.status().tick;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LE(session.status().tick, before + 1);
}

TEST(RigSession, StopFadesARunOutAndTheTableHolds) {
  const auto rig = test::shipped_rig();
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  PlayRun run(1, RunKind::Play, sine_drive(rig, 20.0, 0.01, 1.0, 1), rig, session.ticket());
  std::thread stopper([&] {
    while (run.progress.load() < 3000) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    session.request_stop();
  });
  EXPECT_EQ(session.play(run), RunOutcome::Stopped);
  stopper.join();
  EXPECT_LT(run.progress.load(), run.samples());
  EXPECT_EQ(session.status().servo_mode, control::servo::ServoMode::Hold);
}

TEST(RigSession, AStopMidMotionKeepsPlayingTheDriveWhileItFadesToHold) {
  // Stopped at full motion (10 mm at 1 Hz, 63 mm/s): the drive plays on under the fade, so
  // the table follows a smooth reference back to hold. (Dropping the drive at once froze the
  // command mid-motion: its feed-forward of one sample's velocity pushed the table ~3 mm off
  // the fading reference for the whole ramp.)
  const auto rig = test::shipped_rig();
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  PlayRun run(1, RunKind::Play, sine_drive(rig, 20.0, 0.01, 1.0, 0), rig, session.ticket());
  const RecordedPlay play = play_recording(session, run, 9900, [&] { session.request_stop(); });
  EXPECT_EQ(play.outcome, RunOutcome::Stopped);
  const auto& records = play.records;

  const auto fade = static_cast<std::uint8_t>(control::servo::ServoMode::FadeOut);
  const auto drive = static_cast<std::uint8_t>(control::servo::ServoMode::Drive);
  std::size_t first_fade = records.size();
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (records[i].servo_mode == fade && records[i - 1].servo_mode == drive) {
      first_fade = i;
      break;
    }
  }
  ASSERT_LT(first_fade, records.size()) << "no fade-out recorded";
  ASSERT_GT(first_fade, 1000u);
  // Durations in servo ticks, not records: under load the drain may miss a few records (the
  // ring drops rather than make the servo thread wait).
  double before = 0, during = 0;
  std::uint64_t last_fade_tick = records[first_fade].tick;
  for (std::size_t i = first_fade - 1000; i < first_fade; ++i)
    before = std::max(before, double(std::abs(records[i].feedback_m[0] - records[i].drive_m[0])));
  for (std::size_t i = first_fade; i < records.size() && records[i].servo_mode == fade; ++i) {
    during = std::max(during, double(std::abs(records[i].feedback_m[0] - records[i].drive_m[0])));
    EXPECT_EQ(records[i].run_id, 1u) << "the run plays on through the fade";
    last_fade_tick = records[i].tick;
  }
  const std::uint64_t fade_ticks = last_fade_tick - records[first_fade].tick + 1;
  std::printf("tracking error: %.3f mm before the stop, %.3f mm during the fade (%llu ticks)\n",
              1e3 * before, 1e3 * during, static_cast<unsigned long long>(fade_ticks));
  EXPECT_NEAR(static_cast<double>(fade_ticks), rig.servo.arm_ramp_s * rig.fs_hz, 2.0);
  EXPECT_LE(during, 1.5 * before + 2e-4);
  EXPECT_EQ(session.status().servo_mode, control::servo::ServoMode::Hold);
  EXPECT_LT(std::abs(records.back().feedback_m[0]), 5e-4f) << "back at hold";
}

TEST(RigSession, AbortThenHydraulicsOffLetsTheValveRampFinish) {
  // `abort` with no job runs `hydraulics off` at once: its disarm must not cut the 50 ms ramp.
  const auto rig = test::shipped_rig();
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  PlayRun run(1, RunKind::Play, sine_drive(rig, 20.0, 0.01, 1.0, 0), rig, session.ticket());
  const RecordedPlay play = play_recording(session, run, 9900, [&] {
    session.request_abort();
    session.hydraulics_off();
  });
  EXPECT_EQ(play.outcome, RunOutcome::Aborted);
  const auto& records = play.records;
  const auto abort_mode = static_cast<std::uint8_t>(control::servo::ServoMode::Abort);
  std::size_t first = records.size();
  for (std::size_t i = 0; i < records.size(); ++i)
    if (records[i].servo_mode == abort_mode) {
      first = i;
      break;
    }
  ASSERT_LT(first, records.size());
  ASSERT_GT(first, 0u);
  // In servo ticks, not records (the drain may miss a few under load).
  std::size_t end = first;
  while (end < records.size() && records[end].servo_mode == abort_mode) ++end;
  const std::uint64_t ramp = records[end - 1].tick - records[first].tick + 1;
  EXPECT_GE(ramp, 49u) << "the abort ramp was cut short";
  const float before = std::abs(records[first - 1].valve[4]);
  for (std::size_t i = first; i < end; ++i)
    EXPECT_LE(std::abs(records[i].valve[4]), before + 1e-6f) << "tick " << i - first;
  EXPECT_EQ(session.status().servo_mode, control::servo::ServoMode::Off);
}

TEST(RigSession, ANonFiniteValveCommandLatchesAFaultInsteadOfAQuietNull) {
  // A control law gone non-finite (here a NaN gain, which the loader and `set` refuse) must
  // not be turned into null valves behind an "armed" status: it latches control_invalid.
  auto rig = test::shipped_rig();
  rig.servo.gains[0].kp = std::numeric_limits<double>::quiet_NaN();
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  const HydraulicsOn on = session.hydraulics_on(session.ticket());
  ASSERT_EQ(on.result, HydraulicsOn::Result::Failed);
  EXPECT_NE(on.message.find("control_invalid"), std::string::npos) << on.message;
  const auto s = session.status();
  EXPECT_EQ(s.fault, FaultCode::ControlInvalid);
  EXPECT_EQ(s.servo_mode, control::servo::ServoMode::Off);
}

TEST(RigSession, ADeadlineFaultLatchesOnAHungReadAndResetClearsIt) {
  // On the real clock a 0.1 s DAQ hang (io_hang) misses ~100 periods: the deadline fault.
  // Reset must clear the loop's miss flag too, or the fault latches again on the next tick.
  auto rig = test::shipped_rig("sim-bare.yaml");
  config::FaultEvent hang;
  hang.time_s = 0.05;
  hang.kind = config::FaultKind::IoHang;
  hang.duration_s = 0.1;
  rig.backend.sim.faults.push_back(hang);
  rig.realtime.max_consecutive_misses = 5;  // the target PC's (the simulated rigs tolerate 250)
  RigSession session(rig, /*virtual_time=*/false);
  ASSERT_TRUE(session.start().ok());
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (session.status().fault == FaultCode::None && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(session.status().fault, FaultCode::Deadline);
  session.reset();
  bool cleared = false;
  const auto wait = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!cleared && std::chrono::steady_clock::now() < wait) {
    cleared = session.status().fault == FaultCode::None;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_TRUE(cleared) << "reset never cleared the deadline fault";
}

TEST(RigSession, MotionNeedsPressureAndASensorFaultLatches) {
  auto rig = test::shipped_rig();
  config::FaultEvent nan;
  nan.time_s = 6.5;  // after the hydraulics come up (about 5.5 s of rig time)
  nan.kind = config::FaultKind::SensorDropout;
  nan.actuator = "T1_X1";
  nan.actuator_index = rig.actuator_index("T1_X1");
  nan.sensor = config::SensorKind::Displacement;
  nan.mode = config::DropoutMode::NaN;
  rig.backend.sim.faults.push_back(nan);
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  // Without pressure the servo is off: a run is refused by the station.
  PlayRun early(1, RunKind::Play, sine_drive(rig, 2.0, 0.01, 1.0, 0), rig, session.ticket());
  EXPECT_EQ(session.play(early), RunOutcome::Aborted);
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  PlayRun run(2, RunKind::Play, sine_drive(rig, 5.0, 0.01, 1.0, 0), rig, session.ticket());
  EXPECT_EQ(session.play(run), RunOutcome::Faulted);
  const auto s = session.status();
  EXPECT_EQ(s.fault, FaultCode::SensorInvalid);
  EXPECT_EQ(s.fault_actuator, rig.actuator_index("T1_X1"));
  EXPECT_EQ(s.servo_mode, control::servo::ServoMode::Off);
}

TEST(RigSession, AControlRunsTargetIsPublishedWhileItPlaysAndMapsEachRecordToItsSample) {
  // The live view's `<channel>.reference`: the run carries what it is meant to reproduce, the
  // telemetry thread reads it by run id and sample index; the servo thread never touches it.
  const auto rig = test::shipped_rig();
  RigSession session(rig, /*virtual_time=*/true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  EXPECT_EQ(session.run_target(), nullptr);
  const Eigen::MatrixXd drive = sine_drive(rig, 1.0, 0.002, 2.0, 0);
  Eigen::MatrixXd target = Eigen::MatrixXd::Random(drive.rows(), drive.cols());
  std::shared_ptr<const RunTarget> seen;
  const PlayResult r = session.play(
      RunKind::Control, drive, session.ticket(),
      [&](double) {
        if (!seen) seen = session.run_target();
      },
      &target);
  ASSERT_EQ(r.outcome, RunOutcome::Completed);
  ASSERT_NE(seen, nullptr);
  EXPECT_EQ(seen->g.rows(), drive.rows());
  EXPECT_EQ(session.run_target(), nullptr) << "cleared once the run ended";

  SampleRecord rec;
  rec.run_id = seen->run_id;
  rec.run_index = 123;
  for (Eigen::Index c = 0; c < drive.cols(); ++c) {
    EXPECT_FLOAT_EQ(reference_at(rec, seen.get(), static_cast<std::size_t>(c)),
                    static_cast<float>(target(123, c)));
  }
  EXPECT_TRUE(std::isnan(reference_at(rec, seen.get(), static_cast<std::size_t>(drive.cols()))))
      << "a channel the rig does not have";
  for (const auto& [id, index] : {std::pair<std::uint32_t, std::int64_t>{seen->run_id + 1, 123},
                                  {seen->run_id, -1},
                                  {seen->run_id, drive.rows()}}) {
    rec.run_id = id;
    rec.run_index = index;
    EXPECT_TRUE(std::isnan(reference_at(rec, seen.get(), 0))) << id << " " << index;
  }
  EXPECT_TRUE(std::isnan(reference_at(rec, nullptr, 0)));

  const auto found = find_signal(rig, "X1.reference");
  ASSERT_TRUE(found.ref) << found.error;
  rec.run_id = seen->run_id;
  rec.run_index = 7;
  EXPECT_FLOAT_EQ(static_cast<float>(found.ref->value(rec, seen.get())),
                  static_cast<float>(target(7, 0)));
  std::array<char, SignalRef::kMaxJsonChars> text{};
  rec.run_index = -1;
  const char* end = found.ref->write_json(rec, seen.get(), text.data());
  const auto written = static_cast<std::size_t>(end - text.data());
  EXPECT_EQ(std::string(text.data(), written), "null") << "outside a control run";
  // A play without a target (noise, excitation, learning runs) publishes none.
  const PlayResult plain = session.play(RunKind::Play, drive, session.ticket(),
                                        [&](double) { EXPECT_EQ(session.run_target(), nullptr); });
  EXPECT_EQ(plain.outcome, RunOutcome::Completed);
  session.shutdown();
}

}  // namespace
}  // namespace shake::daemon::rig_session_test
