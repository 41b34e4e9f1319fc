// The stroke trip: a table driven at its velocity limit toward the end stop comes to rest
// inside its stroke, and can be armed there and driven back. How it stops was chosen by
// measuring both ways on the simulated rig: valves to null at once, or closed-loop braking
// (the servo follows a reference that decelerates to rest), from the same state.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "control/servo/drive_buffer.hpp"
#include "safety_support.hpp"
#include "station_rig.hpp"

namespace shake::test::safety_stroke_test {
namespace {

using control::servo::RigCommand;
using control::servo::Vector6;

/// X of both tables: from 0 back to -0.1 m (2 s), a dwell, then up to `v0` (raised cosine
/// over 0.15 s) and on at v0 toward the +x end, past it if nothing stops the table.
Eigen::MatrixXd run_at_the_end(double fs, double v0) {
  const int n = static_cast<int>(5.0 * fs);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, 6);
  const double x0 = -0.1, ta = 0.15;
  double x = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / fs;
    if (t < 2.0) {
      x = x0 * 0.5 * (1 - std::cos(std::numbers::pi * t / 2.0));
    } else if (t >= 2.5) {
      const double s = t - 2.5;
      x += (s < ta ? v0 * 0.5 * (1 - std::cos(std::numbers::pi * s / ta)) : v0) / fs;
    }
    d(i, 0) = d(i, 3) = x;
  }
  return d;
}

enum class Stop { Null, ClosedLoop };

struct Stopping {
  double v_trip = 0;   ///< actuator velocity at the trip (truth)
  double travel = 0;   ///< further travel of the actuator after the trip (truth)
  double p_peak = 0;   ///< largest |pA - pB| after the trip (truth)
  double rest_s = -1;  ///< from the trip until every actuator stays below 10 mm/s
};

/// From the same approach, the trip at x = 0.05 m, then null or closed-loop braking at `a_d`.
Stopping stop_from(const char* config, double v0, Stop how, double a_d = 0) {
  SimServoLoop loop(shipped_rig(config));
  loop.pressurise();
  const double fs = loop.rig.fs_hz;
  const Eigen::MatrixXd d = run_at_the_end(fs, v0);
  const control::servo::DriveBuffer buffer(d, loop.rig.channels, 2, fs);
  loop.servo.start_drive();
  auto& plant = *loop.backend.plant();
  const int x1 = loop.rig.actuator_index("T1_X1");
  RigCommand cmd{}, from{};
  Stopping s;
  int trip = -1, slow = 0;
  double x_trip = 0, x_max = -1, brake_s = 0;
  for (int i = 0; i < d.rows(); ++i) {
    if (trip < 0) {
      buffer.command_at(i, cmd);
    } else if (how == Stop::ClosedLoop) {
      // q(t) = q0 + v0 (t - t^2 / (2 T)): velocity falls linearly to 0 at T = |v0| / a_d.
      const double t = std::min((i - trip) / fs, brake_s);
      const double w = t < brake_s ? 1.0 - t / brake_s : 0.0;
      for (std::size_t k = 0; k < 2; ++k) {
        cmd[k].q = from[k].q + from[k].v * (t - t * t / (2 * brake_s));
        cmd[k].v = from[k].v * w;
        cmd[k].a = t < brake_s ? Vector6(-from[k].v / brake_s) : Vector6::Zero();
      }
    }
    loop.tick(cmd);
    const double x = plant.elongation(x1);
    if (trip < 0 && x >= 0.05) {
      trip = i;
      x_trip = x;
      s.v_trip = plant::actuator_velocity(plant.params(), plant.state(), x1);
      if (how == Stop::Null) loop.servo.disarm();
      for (std::size_t k = 0; k < 2; ++k) {
        from[k].q = loop.servo.telemetry(static_cast<int>(k)).q;
        from[k].v = loop.servo.telemetry(static_cast<int>(k)).v;
      }
      brake_s = std::abs(from[0].v(0)) / std::max(a_d, 1e-9);
    }
    if (trip < 0) continue;
    x_max = std::max(x_max, x);
    for (int k = 0; k < plant.actuator_count(); ++k) {
      const auto& st = plant.state();
      const auto j = plant::RigParams::actuator_index(k);
      s.p_peak = std::max(s.p_peak, std::abs(st[j + 2] - st[j + 3]));
    }
    slow =
        std::abs(plant::actuator_velocity(plant.params(), plant.state(), x1)) < 0.01 ? slow + 1 : 0;
    if (slow == 50 && s.rest_s < 0) s.rest_s = (i - trip - 49) / fs;
    if (i - trip > 2000) break;
  }
  s.travel = x_max - x_trip;
  return s;
}

TEST(SafetyStroke, NullAtOnceStopsShorterThanClosedLoopBraking) {
  for (const char* config : {"sim.yaml", "sim-bare.yaml"}) {
    const auto rig = shipped_rig(config);
    const double a = rig.safety.stroke.deceleration_mps2;  // what the rig can count on
    for (double v0 : {0.8, 0.95}) {
      const Stopping null = stop_from(config, v0, Stop::Null);
      double best_braking = 1e9;
      for (double a_d : {a, 2 * a}) {
        const Stopping braking = stop_from(config, v0, Stop::ClosedLoop, a_d);
        best_braking = std::min(best_braking, braking.travel);
        std::printf(
            "%-13s %.2f m/s: closed-loop braking at %5.1f m/s^2: %5.1f mm further, peak %4.1f "
            "MPa, at rest after %3.0f ms\n",
            config, null.v_trip, a_d, 1e3 * braking.travel, braking.p_peak / 1e6,
            1e3 * braking.rest_s);
      }
      std::printf(
          "%-13s %.2f m/s: valves null at once:             %5.1f mm further, peak %4.1f MPa, "
          "at rest after %3.0f ms\n",
          config, null.v_trip, 1e3 * null.travel, null.p_peak / 1e6, 1e3 * null.rest_s);
      // The choice (ServoStation: abort nulls the valve outputs in the tick of the trip): it
      // stops shorter with the specimen on, and within 2 mm of the best braking on the bare
      // tables, where braking also keeps the valves open for as long as it lasts.
      if (rig.specimen) {
        EXPECT_LT(null.travel, best_braking) << config << " at " << v0 << " m/s";
      } else {
        EXPECT_LT(null.travel, best_braking + 2e-3) << config << " at " << v0 << " m/s";
      }
      // The stroke guard's stopping distance is conservative against the measured one.
      const auto& g = rig.safety.stroke;
      const double v = null.v_trip, w = 2 * std::numbers::pi * g.oil_column_hz;
      const double predicted =
          v * g.reaction_s + std::max(v / w, v * v / (2 * g.deceleration_mps2));
      std::printf("%-13s %.2f m/s: the guard counts on %.1f mm\n", config, v, 1e3 * predicted);
      EXPECT_GT(predicted, null.travel) << config;
    }
  }
}

/// Drives both tables' x toward the +x end at `v0`, expects one of `codes` to stop them inside
/// the stroke, then resets, arms there and drives them back to the centre.
void toward_the_end(const char* config, double v0, std::vector<daemon::FaultCode> codes) {
  const auto cfg = shipped_rig(config);
  StationRig rig(cfg);
  rig.hydraulics_on();
  daemon::PlayRun run(1, daemon::RunKind::Play, run_at_the_end(cfg.fs_hz, v0), cfg);
  rig.start(run);
  const int x1 = cfg.actuator_index("T1_X1");
  double fastest = 0;
  ASSERT_TRUE(rig.run_until(6.0, [&] {
    fastest = std::max(
        fastest, std::abs(plant::actuator_velocity(rig.plant().params(), rig.plant().state(), x1)));
    return rig.status().fault != daemon::FaultCode::None;
  }));
  EXPECT_TRUE(rig.run_until_at_rest(3.0)) << config;
  const daemon::FaultRecord f = rig.status().fault_record;
  EXPECT_NE(std::find(codes.begin(), codes.end(), f.trip.code), codes.end()) << describe(cfg, f);
  EXPECT_EQ(run.outcome.load(), daemon::RunOutcome::Faulted);
  const double half = cfg.tables[0].actuators[4].stroke_m / 2;
  // Truth: never beyond the trip line, so never near the end-stop cushion.
  EXPECT_LT(rig.worst_overtravel(), -cfg.safety.stroke.margin_m) << config;
  EXPECT_LT(rig.fastest_actuator(), 0.01) << "at rest (truth)";
  std::printf(
      "%-13s at %.2f m/s toward the end: %s; came to rest %.1f mm from the end "
      "(the trip line is %.1f mm from it)\n",
      config, fastest, describe(cfg, f).c_str(), 1e3 * (-rig.worst_overtravel()),
      1e3 * cfg.safety.stroke.margin_m);
  if (f.trip.code == daemon::FaultCode::StrokeLimit) {
    EXPECT_EQ(f.trip.actuator, x1) << describe(cfg, f);
    ASSERT_GE(f.null_tick, 0);
    EXPECT_EQ(f.null_tick, static_cast<std::int64_t>(f.tick)) << "valves null in that tick";
  }

  // Recoverable: at rest the cause is gone, so reset (hydraulics off first) clears it; the
  // hydraulics come on and arm the servo there, the table holds without tripping again, and a
  // drive fades it back inward from the pose it is at. Hydraulics off there and on again arm
  // it at the centre (a run fades back to the pose it was armed at: near the end, beyond the
  // DOF displacement limit, which a fade back out there would trip).
  EXPECT_FALSE(f.cause_present) << describe(cfg, f);
  rig.reset();
  ASSERT_EQ(rig.status().fault, daemon::FaultCode::None)
      << describe(cfg, rig.status().fault_record);
  rig.hydraulics_on();
  ASSERT_EQ(rig.status().servo_mode, control::servo::ServoMode::Hold);
  EXPECT_EQ(rig.status().fault, daemon::FaultCode::None)
      << describe(cfg, rig.status().fault_record);
  const double near_end = rig.elongation(x1);
  EXPECT_GT(near_end, half - 0.03) << "armed near the end";
  daemon::PlayRun back(2, daemon::RunKind::Play, Eigen::MatrixXd::Zero(3000, 6), cfg);
  rig.start(back);
  rig.run(2.0);  // the fade-in (arm_ramp_s, 1 s) has brought it to the drive: the centre
  EXPECT_LT(std::abs(rig.elongation(x1)), 2e-3) << "back at the centre from " << near_end << " m";
  EXPECT_EQ(rig.status().fault, daemon::FaultCode::None)
      << describe(cfg, rig.status().fault_record);
  rig.hydraulics_off();
  EXPECT_EQ(back.outcome.load(), daemon::RunOutcome::Aborted);
  rig.hydraulics_on();
  EXPECT_LT(std::abs(rig.elongation(x1)), 2e-3) << "armed at the centre";
  daemon::PlayRun next(3, daemon::RunKind::Play, Eigen::MatrixXd::Zero(2000, 6), cfg);
  EXPECT_EQ(rig.play(next), daemon::RunOutcome::Completed)
      << describe(cfg, rig.status().fault_record);
  EXPECT_EQ(rig.status().fault, daemon::FaultCode::None)
      << describe(cfg, rig.status().fault_record);
}

TEST(SafetyStroke, AtTheVelocityLimitTowardTheEndTheStrokeTripStopsTheTableInsideTheStroke) {
  for (const char* config : {"sim.yaml", "sim-bare.yaml"}) {
    const auto cfg = shipped_rig(config);
    // Just below the runtime velocity limit (1.0 m/s in x), which would trip first.
    toward_the_end(config, 0.85 * cfg.safety.dof_velocity_mps.limit[0],
                   {daemon::FaultCode::StrokeLimit});
  }
}

TEST(SafetyStroke, BeyondTheVelocityLimitTheStopTripAndTheStrokeGuardStopTheTableInside) {
  // The velocity limit trips first (action stop: a fade to hold); should the fade not stop the
  // table in time, the stroke guard escalates to an abort.
  for (const char* config : {"sim.yaml", "sim-bare.yaml"}) {
    const auto cfg = shipped_rig(config);
    toward_the_end(config, 1.1 * cfg.safety.dof_velocity_mps.limit[0],
                   {daemon::FaultCode::LimitVelocity});
  }
}

}  // namespace
}  // namespace shake::test::safety_stroke_test
