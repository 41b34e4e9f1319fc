// Sensor readings: truth + noise of the configured RMS, quantised by the ADC; accelerometers
// kinematic; deterministic for a seed and different for another seed.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "plant_sim/converter.hpp"
#include "plant_sim/noise_source.hpp"
#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::sensors_test {
namespace {

struct Readings {
  std::array<double, 16> d{}, p{}, a{};
  double supply = 0;
  SensorOutputs view() { return {d, p, a, 0.0}; }
};

Readings sample(Plant& plant) {
  Readings r;
  SensorOutputs out = r.view();
  plant.sample(out);
  r.supply = out.supply_pressure_pa;
  return r;
}

// A short run with some valve motion, every reading of every tick.
std::vector<Readings> run(std::uint64_t seed, config::PlantScaleConfig scale = {},
                          bool noise = true) {
  config::RigConfig rig = test::shipped_rig("sim.yaml");
  rig.backend.sim.seed = seed;
  rig.backend.sim.plant_scale = scale;
  if (!noise) {
    for (auto* c : {&rig.sensors.displacement, &rig.sensors.pressure, &rig.sensors.acceleration})
      c->noise_rms = 0;
  }
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  std::vector<Readings> out;
  for (int k = 0; k < 300; ++k) {
    u[4] = u[5] = 0.05 * std::sin(0.03 * k);
    plant.step(u);
    out.push_back(sample(plant));
  }
  return out;
}

TEST(Sensors, SameSeedIsBitIdenticalAndAnotherSeedOnlyChangesTheNoise) {
  const auto a = run(1), b = run(1), c = run(2);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Readings)), 0);
  // Another seed: different readings, but the same underlying motion (differences of noise).
  int differ = 0;
  double sum_sq = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    for (int i = 0; i < 16; ++i) {
      differ += a[k].p[static_cast<std::size_t>(i)] != c[k].p[static_cast<std::size_t>(i)];
      const double e = a[k].p[static_cast<std::size_t>(i)] - c[k].p[static_cast<std::size_t>(i)];
      sum_sq += e * e;
    }
  }
  EXPECT_GT(differ, static_cast<int>(0.9 * 16 * static_cast<double>(a.size())));
  const double rms = std::sqrt(sum_sq / (16.0 * static_cast<double>(a.size())));
  const config::RigConfig rig = test::shipped_rig("sim.yaml");
  EXPECT_NEAR(rms, std::sqrt(2.0) * rig.sensors.pressure.noise_rms, 0.1 * std::sqrt(2.0) * 2e4);
}

TEST(Sensors, ReadingsAtRestAreTruthPlusConfiguredNoiseOnTheAdcGrid) {
  const config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  const Converter lvdt{rig.sensors.displacement.range, rig.sensors.displacement.bits};
  const std::vector<double> null(16, 0.0);
  double sum = 0, sum_sq = 0, accel_sq = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    plant.step(null);
    const Readings r = sample(plant);
    const double truth = plant.elongation(0);
    const double e = r.d[0] - truth;
    sum += e;
    sum_sq += e * e;
    accel_sq += r.a[4] * r.a[4];
    const double code = r.d[0] / lvdt.step();
    EXPECT_NEAR(code, std::round(code), 1e-9);  // on the ADC grid
  }
  const double mean = sum / n, rms = std::sqrt(sum_sq / n - mean * mean);
  // White noise plus uniform quantisation error: sqrt(sigma^2 + q^2 / 12).
  const double sigma = rig.sensors.displacement.noise_rms, q = lvdt.step();
  EXPECT_NEAR(rms, std::sqrt(sigma * sigma + q * q / 12.0), 0.1 * sigma);
  EXPECT_LT(std::abs(mean), 4 * sigma / std::sqrt(n) + q / 2);
  // The table is still, so accelerometers (gravity removed) read only their noise.
  EXPECT_NEAR(std::sqrt(accel_sq / n), rig.sensors.acceleration.noise_rms,
              0.15 * rig.sensors.acceleration.noise_rms);
}

TEST(Sensors, AccelerometerReadsTheKinematicAccelerationAlongItsAxis) {
  config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  rig.sensors.acceleration.noise_rms = 0;
  Plant plant(rig, {.initial_supply_pa = 25e6});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  u[4] = u[5] = 0.2;
  for (int k = 0; k < 20; ++k) plant.step(u);
  const Readings r = sample(plant);
  const double truth_g = plant.acceleration(0)[0] / rig.gravity_mps2;
  const Converter adc{rig.sensors.acceleration.range, rig.sensors.acceleration.bits};
  EXPECT_NEAR(r.a[4], truth_g, adc.step());
  EXPECT_GT(std::abs(truth_g), 0.05);
}

TEST(Sensors, ConverterQuantisesClipsAndKeepsZeroExact) {
  const Converter c{1.0, 16};
  EXPECT_EQ(c.quantise(0.0), 0.0);
  EXPECT_DOUBLE_EQ(c.quantise(2.0), 1.0 - c.step());
  EXPECT_DOUBLE_EQ(c.quantise(-2.0), -1.0);
  EXPECT_DOUBLE_EQ(c.quantise(0.3 * c.step()), 0.0);
  EXPECT_DOUBLE_EQ(c.quantise(0.7 * c.step()), c.step());
}

TEST(Sensors, ValveCommandsPassTheDacGrid) {
  const config::RigConfig rig = test::shipped_rig("sim-bare.yaml");
  Plant plant(rig);
  std::vector<double> u(16, 0.0);
  u[0] = 0.123456789;
  u[1] = 1.7;  // beyond full opening: clipped
  plant.step(u);
  const double q = std::ldexp(1.0, -(rig.sensors.valve_dac_bits - 1));
  EXPECT_DOUBLE_EQ(plant.applied_valve()[0], std::nearbyint(0.123456789 / q) * q);
  EXPECT_DOUBLE_EQ(plant.applied_valve()[1], 1.0 - q);
  EXPECT_EQ(plant.applied_valve()[2], 0.0);
}

TEST(Sensors, NoiseSourceIsStandardNormal) {
  NoiseSource n(42);
  double s = 0, s2 = 0;
  const int count = 200000;
  for (int i = 0; i < count; ++i) {
    const double v = n.normal();
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / count, 0.0, 0.01);
  EXPECT_NEAR(s2 / count, 1.0, 0.01);
}

// backend.sim.plant_scale.accelerometer_gain: every accelerometer reads that much of what it
// feels; the motion and the other sensors are the same (without noise, to see it exactly).
TEST(Sensors, AnAccelerometerGainScalesTheAccelerationsOnly) {
  const auto a = run(1, {}, false), b = run(1, {.accelerometer_gain = 1.05}, false);
  double ab = 0, aa = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].d, b[k].d);
    EXPECT_EQ(a[k].p, b[k].p);
    for (std::size_t i = 0; i < 16; ++i) {
      ab += a[k].a[i] * b[k].a[i];
      aa += a[k].a[i] * a[k].a[i];
    }
  }
  ASSERT_GT(aa, 0.0);
  EXPECT_NEAR(ab / aa, 1.05, 1e-3);  // the ADC's step (0.15 mg) against 0.1-g motion
}

}  // namespace
}  // namespace shake::plant::sensors_test
