// The inner loop on the simulated rig with the shipped gains (issue 4's acceptance figures).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "config/load.hpp"
#include "control/servo/drive_buffer.hpp"
#include "control/tuning/loop_stability.hpp"
#include "daemon/jobs/servo_response.hpp"
#include "sim_servo_loop.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::servo_on_rig_test {
namespace {

using control::servo::RigCommand;

TEST(ServoOnRig, TracksA1HzSineOf50mmInXOnBothTables) {
  test::SimServoLoop loop(test::shipped_rig());
  loop.pressurise();
  const double fs = loop.rig.fs_hz, f = 1.0, amp = 0.05, w = 2 * std::numbers::pi * f;
  // 8 s: a 2 s raised-cosine fade-in, 6 s of full amplitude of which the last 4 are measured.
  const int n = static_cast<int>(8 * fs);
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(n, 6);
  for (int i = 0; i < n; ++i) {
    const double t = i / fs;
    const double env = t < 2 ? 0.5 * (1 - std::cos(std::numbers::pi * t / 2)) : 1.0;
    drive(i, 0) = drive(i, 3) = amp * env * std::sin(w * t);  // X1 and X2
  }
  const control::servo::DriveBuffer buffer(drive, loop.rig.channels, 2, fs);
  loop.servo.start_drive();
  RigCommand cmd{};
  double err2[2] = {0, 0}, max_rotation = 0, max_fight = 0;
  int measured = 0;
  for (int i = 0; i < n; ++i) {
    buffer.command_at(i, cmd);
    loop.tick(cmd);
    if (i < 4 * fs) continue;
    ++measured;
    for (int t = 0; t < 2; ++t) {
      const auto& tel = loop.servo.telemetry(t);
      const double e = tel.q(0) - cmd[static_cast<std::size_t>(t)].q(0);
      err2[t] += e * e;
      max_rotation = std::max(max_rotation, tel.q.tail<3>().cwiseAbs().maxCoeff());
      max_fight = std::max(max_fight, tel.internal_pressure_pa);
    }
  }
  for (int t = 0; t < 2; ++t) {
    const double rms = std::sqrt(err2[t] / measured);
    EXPECT_LT(rms, 0.02 * amp) << "table " << t << " X error RMS " << rms << " m";
    std::printf("table %d: X error RMS %.3f %% of amplitude\n", t, 100 * rms / amp);
  }
  std::printf("max rotation %.2e rad, max force fight %.2f MPa\n", max_rotation, max_fight / 1e6);
  EXPECT_LT(max_rotation, 1e-4) << "rad";
  EXPECT_LT(max_fight, 0.05 * loop.rig.hydraulics.supply_pressure_pa) << "Pa";
}

TEST(ServoOnRig, EachTranslationHasTheDocumentedBandwidth) {
  const auto rig = test::shipped_rig();
  for (auto dof : {config::Dof::X, config::Dof::Y, config::Dof::Z}) {
    daemon::DofResponseSpec spec;
    spec.dof = dof;
    spec.f_hz = {1, 2, 4, 6, 8, 10, 11, 12, 13, 14, 16, 18};
    const auto b = daemon::bandwidth_of(daemon::measure_dof_response(rig, spec));
    std::printf("%s: bandwidth %.1f Hz, peaking %.2f dB\n", config::dof_name(dof), b.bandwidth_hz,
                b.peaking_db);
    EXPECT_GE(b.bandwidth_hz, 10.0) << config::dof_name(dof);
    EXPECT_LE(b.peaking_db, 3.0) << config::dof_name(dof);
  }
}

TEST(ServoOnRig, TheBandwidthsAtTwoAndFourKilohertzAreThoseAtOne) {
  // rig.fs_hz sets the servo's discretisation (its filters and derivatives are in seconds),
  // the plant's tick and the safety monitor's times; the closed loop must not depend on it.
  const auto at = [](double fs_hz, config::Dof dof) {
    // sim.yaml at that rate, loaded as the daemon loads it (the derived settings follow).
    const auto base = test::shipped_rig();
    std::string text = base.source_text;
    const auto key = text.find("fs_hz: 1000 ");
    EXPECT_NE(key, std::string::npos);
    text.replace(key, 12, "fs_hz: " + std::to_string(static_cast<int>(fs_hz)) + " ");
    const auto loaded = config::parse_rig_config(text, base.source_file);
    EXPECT_TRUE(loaded.ok());
    const config::RigConfig rig = *loaded.rig;
    EXPECT_DOUBLE_EQ(rig.fs_hz, fs_hz);
    daemon::DofResponseSpec spec;
    spec.dof = dof;
    spec.f_hz = {1, 2, 4, 6, 8, 10, 11, 12, 13, 14, 16, 18, 20, 22, 24, 28};  // z: -3 dB near 25 Hz
    return daemon::bandwidth_of(daemon::measure_dof_response(rig, spec));
  };
  for (auto dof : {config::Dof::X, config::Dof::Z}) {
    const auto one = at(1000, dof);
    for (const double fs : {2000.0, 4000.0}) {
      const auto b = at(fs, dof);
      std::printf("%s at %.0f Hz: bandwidth %.2f Hz (%.2f at 1 kHz), peaking %.2f dB (%.2f)\n",
                  config::dof_name(dof), fs, b.bandwidth_hz, one.bandwidth_hz, b.peaking_db,
                  one.peaking_db);
      EXPECT_NEAR(b.bandwidth_hz, one.bandwidth_hz, 0.05 * one.bandwidth_hz)
          << config::dof_name(dof) << " at " << fs << " Hz";
      EXPECT_NEAR(b.peaking_db, one.peaking_db, 1.0) << config::dof_name(dof) << " at " << fs;
    }
  }
}

TEST(ServoOnRig, AStepRisesAsFastAsTheBandwidthSays) {
  // The step is played as a drive is: through the drive buffer, whose derivatives feed the
  // feed-forward. Its edge is a 20 ms raised cosine (content well above the 10 Hz asked for,
  // but no velocity pulse that would saturate the valves: a lab's "step" is band-limited too;
  // the edge alone rises 10-90 % in 12 ms).
  test::SimServoLoop loop(test::shipped_rig());
  loop.pressurise();
  const double step = 0.002;
  const int n = 2500, at = 1500, edge = 20;
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(n, 6);
  for (int i = at; i < n; ++i) {
    const double s = std::min(1.0, (i - at) / double(edge));
    drive(i, 0) = drive(i, 3) = step * 0.5 * (1 - std::cos(std::numbers::pi * s));  // X1, X2
  }
  const control::servo::DriveBuffer buffer(drive, loop.rig.channels, 2, loop.rig.fs_hz);
  loop.servo.start_drive();
  RigCommand cmd{};
  int t10 = -1, t90 = -1;
  double peak = 0;
  for (int i = 0; i < n; ++i) {
    buffer.command_at(i, cmd);
    loop.tick(cmd);
    if (i < at) continue;
    const double x = loop.servo.telemetry(0).q(0);
    peak = std::max(peak, x);
    if (t10 < 0 && x >= 0.1 * step) t10 = i;
    if (t90 < 0 && x >= 0.9 * step) t90 = i;
  }
  ASSERT_GE(t90, 0) << "never reached 90 % of the step";
  // A first-order loop of 10 Hz bandwidth rises 10-90 % in 0.35 / 10 Hz = 35 ms.
  EXPECT_LE(t90 - t10, 35) << "rise time in ms";
  std::printf("step: rise 10-90 %% %d ms, overshoot %.1f %%\n", t90 - t10, 100 * (peak / step - 1));
  EXPECT_LT(peak, 1.3 * step) << "overshoot";
  EXPECT_NEAR(loop.servo.telemetry(0).q(0), step, 0.05 * step) << "settles on the step";
}

TEST(ServoOnRig, HoldsStillAtRestWithHydraulicsOn) {
  test::SimServoLoop loop(test::shipped_rig());
  loop.pressurise();
  for (int i = 0; i < 3000; ++i) loop.tick(RigCommand{});
  for (int t = 0; t < 2; ++t) {
    EXPECT_LT(loop.servo.telemetry(t).q.head<3>().cwiseAbs().maxCoeff(), 2e-4) << "table " << t;
  }
}

TEST(ServoOnRig, TheTickAllocatesNothing) {
  auto rig = test::shipped_rig();
  rig.servo.friction_compensation.coulomb_n = 500.0;  // its path too (the sine reverses)
  test::SimServoLoop loop(rig);
  loop.pressurise();
  Eigen::MatrixXd drive = Eigen::MatrixXd::Zero(2000, 6);
  for (int i = 0; i < 2000; ++i) drive(i, 1) = 0.01 * std::sin(0.01 * i);
  const control::servo::DriveBuffer buffer(drive, loop.rig.channels, 2, loop.rig.fs_hz);
  loop.servo.start_drive();
  RigCommand cmd{};
  {
    test::NoAllocGuard guard("2000 ticks of read -> servo law -> write on the sim backend");
    for (int i = 0; i < 2000; ++i) {
      buffer.command_at(i, cmd);
      loop.tick(cmd);
    }
  }
}

}  // namespace
}  // namespace shake::servo_on_rig_test

namespace shake::servo_on_rig_test {
namespace {

TEST(ServoOnRig, LargeDrivesDoNotSetTheLoopRinging) {
  // Regressions: with more acceleration feedback (ka 0.018) the loop through valve, oil column
  // and platform rang at ~100 Hz under earthquake-size drives (0.20 here, 2 g in a campaign);
  // with rotation kp 20 the bare platform (small inertia: high rotational oil-column modes)
  // rang at 50-100 Hz at any amplitude (ratio 2.5-3.4), and with kp 10 still under earthquake
  // drives (test_campaign_bare). One gain set serves both rigs.
  for (const char* config : {"sim.yaml", "sim-bare.yaml"}) {
    const auto ratio = daemon::high_frequency_ratio(test::shipped_rig(config));
    for (int d = 0; d < 3; ++d) {
      std::printf("%s %s: acceleration above 40 Hz / below %.3f\n", config,
                  config::dof_name(static_cast<config::Dof>(d)),
                  ratio[static_cast<std::size_t>(d)]);
      EXPECT_LT(ratio[static_cast<std::size_t>(d)], 0.12) << config;
    }
  }
}

}  // namespace
}  // namespace shake::servo_on_rig_test

namespace shake::servo_on_rig_test {
namespace {

/// The largest translation of either table over the last second of 3 s at rest after a 1 mm
/// step in X, with every feedback gain scaled by `factor`.
double residual_motion(double factor) {
  auto rig = test::shipped_rig();
  for (auto& g : rig.servo.gains) {
    g.kp *= factor;
    g.kv *= factor;
    g.ka *= factor;
  }
  rig.servo.force_balance_gain *= factor;
  test::SimServoLoop loop(rig);
  loop.pressurise();
  loop.servo.start_drive();
  RigCommand step{};
  step[0].q(0) = 1e-3;
  double worst = 0;
  for (int i = 0; i < 3000; ++i) {
    loop.tick(i < 100 ? step : RigCommand{});
    if (i < 2000) continue;
    for (int t = 0; t < 2; ++t) {
      worst = std::max(worst, loop.servo.telemetry(t).q.head<3>().cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

TEST(ServoOnRig, TheStabilityCheckAgreesWithTheSimulatedRig) {
  // control/tuning/loop_stability's margin, from the linearised loop, against the nonlinear
  // plant: below it a disturbance dies out, above it the table does not come back to rest.
  const auto rig = test::shipped_rig();
  const double margin =
      control::tuning::analyse_loop(rig, control::servo::ServoGains::from_config(rig.servo))
          .gain_margin();
  // Seen: 3.4e-5 m at 0.9 and 1.0 times the margin, 1.7e-4 at 1.1, 1.2e-3 at 1.5: the
  // linear model places the nonlinear rig's edge within 10 %.
  const double below = residual_motion(0.9 * margin);
  const double past = residual_motion(1.1 * margin);
  const double above = residual_motion(1.5 * margin);
  std::printf("margin %.3f: residual %.3g m at 0.9x, %.3g m at 1.1x, %.3g m at 1.5x\n", margin,
              below, past, above);
  EXPECT_LT(below, 1e-4);
  EXPECT_GT(past, 3 * below);
  EXPECT_GT(above, 10 * below);
}

}  // namespace
}  // namespace shake::servo_on_rig_test
