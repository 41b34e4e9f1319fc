// The review's holes, one test each, through RigSession as the daemon runs it (virtual time),
// using only what the daemon had before the safety monitor: each of them fails without it.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "daemon/station/rig_session.hpp"
#include "earthquake_drive.hpp"

namespace shake::daemon::safety_regressions_test {
namespace {

/// An earthquake drive (El Centro at 60 % of the limits) and the time of its strongest X1
/// motion on the rig's fault clock (hydraulics on takes 5.5 s).
struct Drive {
  Eigen::MatrixXd drive;
  double strong_s = 0;
};
Drive earthquake(const config::RigConfig& rig) {
  Drive d;
  d.drive = test::displacement_drive(test::shipped_earthquake(rig, test::kElCentro, 0.6),
                                     rig.gravity_mps2);
  Eigen::Index i = 0;
  d.drive.col(0).cwiseAbs().maxCoeff(&i);
  d.strong_s = 5.5 + static_cast<double>(i) / rig.fs_hz - 0.3;
  return d;
}

RunOutcome play_with(config::RigConfig rig, const config::FaultEvent& e) {
  const Drive d = earthquake(rig);
  rig.backend.sim.faults.push_back(e);
  RigSession session(rig, true);
  EXPECT_TRUE(session.start().ok());
  EXPECT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  PlayRun run(1, RunKind::Play, d.drive, rig, session.ticket());
  const RunOutcome o = session.play(run);
  EXPECT_NE(session.status().fault, FaultCode::None);
  if (!e.actuator.empty()) {
    EXPECT_EQ(session.status().fault_actuator, e.actuator_index);
  }
  return o;
}

config::FaultEvent at_strong_motion(const config::RigConfig& rig, config::FaultKind kind,
                                    const std::string& actuator = "") {
  return test::fault_event(rig, earthquake(rig).strong_s, kind, actuator);
}

TEST(SafetyRegressions, AStuckLvdtDuringADriveLatchesAFaultOnItsActuator) {
  const auto rig = test::shipped_rig();
  auto e = at_strong_motion(rig, config::FaultKind::SensorDropout, "T1_X1");
  e.sensor = config::SensorKind::Displacement;
  e.mode = config::DropoutMode::Stuck;
  EXPECT_EQ(play_with(rig, e), RunOutcome::Faulted);
}

TEST(SafetyRegressions, ABiasedLvdtLatchesAFaultOnItsActuator) {
  const auto rig = test::shipped_rig();
  auto e = at_strong_motion(rig, config::FaultKind::SensorBias, "T1_X1");
  e.sensor = config::SensorKind::Displacement;
  e.bias = 5e-3;
  EXPECT_EQ(play_with(rig, e), RunOutcome::Faulted);
}

TEST(SafetyRegressions, AStuckValveLatchesAFaultOnItsActuator) {
  const auto rig = test::shipped_rig();
  EXPECT_EQ(play_with(rig, at_strong_motion(rig, config::FaultKind::ValveStuck, "T2_X1")),
            RunOutcome::Faulted);
}

TEST(SafetyRegressions, APartialSupplyLossTrips) {
  const auto rig = test::shipped_rig();
  auto e = at_strong_motion(rig, config::FaultKind::SupplyLoss);
  e.pressure_pa = 15e6;  // well above the 2.5 MPa that alone latched before
  EXPECT_EQ(play_with(rig, e), RunOutcome::Faulted);
}

/// X of both tables toward the +x end at `v0` from -0.1 m (see test_safety_stroke.cpp).
Eigen::MatrixXd toward_the_end(double fs, double v0) {
  const int n = static_cast<int>(5.0 * fs);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, 6);
  double x = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i / fs;
    if (t < 2.0) {
      x = -0.1 * 0.5 * (1 - std::cos(std::numbers::pi * t / 2.0));
    } else if (t >= 2.5) {
      const double s = t - 2.5;
      x += (s < 0.15 ? v0 * 0.5 * (1 - std::cos(std::numbers::pi * s / 0.15)) : v0) / fs;
    }
    d(i, 0) = d(i, 3) = x;
  }
  return d;
}

TEST(SafetyRegressions, AStrokeTripStopsInsideTheStrokeAndTheTableCanBeArmedThere) {
  const auto rig = test::shipped_rig();
  RigSession session(rig, true);
  ASSERT_TRUE(session.start().ok());
  ASSERT_EQ(session.hydraulics_on(session.ticket()).result, HydraulicsOn::Result::Reached);
  std::atomic<bool> done{false};
  double furthest = 0;
  std::thread drain([&] {  // the LVDT of T1_X1 through the sample ring
    rt::Sequenced<SampleRecord> r;
    while (!done.load()) {
      while (session.samples().pop(r))
        furthest = std::max(furthest, double(std::abs(r.value.displacement_m[4])));
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  PlayRun run(1, RunKind::Play, toward_the_end(rig.fs_hz, 0.85), rig, session.ticket());
  EXPECT_EQ(session.play(run), RunOutcome::Faulted);
  EXPECT_EQ(session.status().fault, FaultCode::StrokeLimit);
  session.reset();
  // Armed where it stopped (near the end), the servo holds it: no new trip at once.
  const HydraulicsOn rearmed = session.hydraulics_on(session.ticket());
  EXPECT_EQ(rearmed.result, HydraulicsOn::Result::Reached)
      << rearmed.message << " (fault " << fault_name(session.status().fault) << ")";
  done = true;
  drain.join();
  EXPECT_LT(furthest, rig.tables[0].actuators[4].stroke_m / 2 - rig.safety.stroke.margin_m)
      << "the table ran past the trip line toward its end stop";
}

}  // namespace
}  // namespace shake::daemon::safety_regressions_test
