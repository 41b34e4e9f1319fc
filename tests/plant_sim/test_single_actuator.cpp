// One actuator on a mass: the oil-column resonance and the no-load velocity from the data sheet.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "plant_sim/plant_test_support.hpp"
#include "plant_sim/single_actuator_rig.hpp"

namespace shake::plant::single_actuator_test {
namespace {

constexpr double kStep = 1e-4;

SingleActuatorParams rig_actuator_on(double mass_kg, double stroke_m) {
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  SingleActuatorParams p;
  p.actuator = ActuatorParams::from_config(rig, stroke_m);
  p.mass_kg = mass_kg;
  p.supply_pa = rig.hydraulics.supply_pressure_pa;
  return p;
}

// Acceleration amplitude of the mass under a small sinusoidal valve command at f.
double acceleration_response(const SingleActuatorParams& p, double f, double amplitude) {
  SingleActuatorState x = single_actuator_rest(p);
  Rk4Workspace<SingleActuatorState> w;
  const double duration = 2.0, sample = 1e-3;
  std::vector<double> accel;
  for (int k = 0; k < static_cast<int>(duration / sample); ++k) {
    const double t = k * sample;
    const double u = amplitude * std::sin(2.0 * std::numbers::pi * f * t);
    single_actuator_advance(p, x, u, sample, kStep, w);
    accel.push_back(single_actuator_derivative(p, x, u)[5]);
  }
  return test::amplitude_at(accel, sample, f);
}

TEST(SingleActuator, SmallSignalResonanceIsTheOilColumnFrequency) {
  // f_h = sqrt(k_h / m) / 2 pi with k_h = 2 beta A^2 / V, V = A s/2 + V0 (the brief's 40.6 MN/m).
  const SingleActuatorParams p = rig_actuator_on(2000.0, 0.25);
  const double v = p.actuator.area_m2 * 0.125 + p.actuator.dead_volume_m3;
  const double k_h = 2.0 * p.actuator.bulk_modulus_pa * p.actuator.area_m2 * p.actuator.area_m2 / v;
  EXPECT_NEAR(k_h, p.actuator.hydraulic_stiffness(0.0), 1e-6 * k_h);
  EXPECT_NEAR(k_h, 40.6e6, 0.1e6);
  const double f_h = std::sqrt(k_h / p.mass_kg) / (2.0 * std::numbers::pi);

  const double peak = test::peak_frequency(
      [&](double f) { return acceleration_response(p, f, 0.02); }, 10.0, 40.0, 1.0, 0.1);
  EXPECT_NEAR(peak, f_h, 0.05 * f_h) << "oil-column frequency " << f_h << " Hz";
}

TEST(SingleActuator, SaturatedValveGivesTheRatedNoLoadVelocity) {
  // Long stroke so that the mass reaches its steady speed well before an end stop.
  const SingleActuatorParams p = rig_actuator_on(500.0, 2.0);
  SingleActuatorState x = single_actuator_rest(p, -0.9);
  Rk4Workspace<SingleActuatorState> w;
  while (x[4] < 0.0) single_actuator_advance(p, x, 1.5, 1e-3, kStep, w);  // command beyond 1
  // Ideal: v0 = Qr sqrt(Ps / dp_r) / A. Friction needs a load pressure PL = (Fc + cv v) / A, so
  // the valve sees Ps - PL: v = Kq sqrt(Ps - PL(v)) / A, solved by fixed-point iteration.
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  const double qr = rig.actuator.valve.rated_flow_lpm / 60000.0;
  const double a = p.actuator.area_m2;
  const double ideal = qr * std::sqrt(p.supply_pa / rig.actuator.valve.rated_pressure_drop_pa) / a;
  const double kq = qr / std::sqrt(rig.actuator.valve.rated_pressure_drop_pa);
  double expected = ideal;
  for (int i = 0; i < 50; ++i) {
    const double pl = (p.actuator.coulomb_n + p.actuator.viscous_nspm * expected) / a;
    expected = kq * std::sqrt(p.supply_pa - pl) / a;
  }
  EXPECT_NEAR(x[5], expected, 0.005 * expected) << "ideal " << ideal;
  EXPECT_NEAR(x[5], ideal, 0.02 * ideal);
  EXPECT_GT(x[5], 1.6);  // 400 L/min at 7 MPa on 75 cm^2 at 25 MPa: about 1.68 m/s
}

TEST(SingleActuator, ReversedSaturatedValveRetractsAtTheSameSpeed) {
  const SingleActuatorParams p = rig_actuator_on(500.0, 2.0);
  SingleActuatorState x = single_actuator_rest(p, 0.9);
  Rk4Workspace<SingleActuatorState> w;
  while (x[4] > 0.0) single_actuator_advance(p, x, -1.5, 1e-3, kStep, w);
  SingleActuatorState y = single_actuator_rest(p, -0.9);
  while (y[4] < 0.0) single_actuator_advance(p, y, 1.5, 1e-3, kStep, w);
  EXPECT_NEAR(-x[5], y[5], 1e-3 * y[5]);  // symmetric cylinder, symmetric valve
}

TEST(SingleActuator, EndStopHoldsThePistonNearTheStrokeLimit) {
  const SingleActuatorParams p = rig_actuator_on(2000.0, 0.25);
  SingleActuatorState x = single_actuator_rest(p);
  Rk4Workspace<SingleActuatorState> w;
  single_actuator_advance(p, x, 1.0, 1.0, kStep, w);
  // Full flow pushes into the cushion; the stop force balances A (pA - pB) <= A Ps.
  const double max_penetration = p.actuator.area_m2 * p.supply_pa / p.actuator.stop_stiffness_npm;
  EXPECT_GT(x[4], 0.125);
  EXPECT_LT(x[4], 0.125 + 1.05 * max_penetration);
  EXPECT_NEAR(x[5], 0.0, 1e-3);
}

}  // namespace
}  // namespace shake::plant::single_actuator_test
