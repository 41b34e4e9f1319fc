// Cost of one 1 kHz plant tick: both tables, 16 actuators, the specimen, default substeps.
// Target: <= 10 us per tick (>= 100x faster than real time on one core).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "hal/sim_backend.hpp"
#include "plant_sim/plant.hpp"

namespace {

shake::config::RigConfig rig(const char* name) {
  return shake::config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/" + name);
}

void report(benchmark::State& state, int substeps) {
  state.counters["substeps"] = substeps;
  state.counters["us_per_tick"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                    benchmark::Counter::kIsRate);
}

// Plant step (substeps RK4 on the whole rig) + a full sensor sample, with a moving drive.
void plant_tick(benchmark::State& state, const char* config, int substeps) {
  shake::plant::Plant plant(rig(config), {.initial_supply_pa = 25e6, .substeps = substeps});
  plant.set_supply_target(25e6);
  std::vector<double> u(16, 0.0);
  std::array<double, 16> d{}, p{}, a{};
  shake::plant::SensorOutputs out{d, p, a, 0.0};
  std::uint64_t k = 0;
  for (auto _ : state) {
    const double c = 0.05 * std::sin(0.01 * static_cast<double>(k++));
    for (std::size_t i = 0; i < u.size(); ++i) u[i] = (i % 3 == 0 ? 1.0 : -0.5) * c;
    plant.step(u);
    plant.sample(out);
    benchmark::DoNotOptimize(out.pressure_pa.data());
  }
  report(state, plant.substeps());
}

void BM_PlantTick_Specimen_Default(benchmark::State& s) {
  plant_tick(s, "sim.yaml", 0);
}
void BM_PlantTick_Bare_Default(benchmark::State& s) {
  plant_tick(s, "sim-bare.yaml", 0);
}
void BM_PlantTick_Specimen_Substeps(benchmark::State& s) {
  plant_tick(s, "sim.yaml", static_cast<int>(s.range(0)));
}

// The same tick through the HAL (SimBackend read + write), as the servo loop sees it.
void BM_SimBackendCycle(benchmark::State& state) {
  shake::hal::SimBackend b;
  if (auto err = b.configure(rig("sim.yaml"))) {
    state.SkipWithError(err->c_str());
    return;
  }
  b.set_supply_pressure_target(25e6);
  b.activate();
  shake::hal::SensorFrame f;
  shake::hal::CommandFrame c;
  c.actuators = 16;
  for (auto _ : state) {
    b.read(f);
    c.valve[4] = c.valve[5] = 0.01 * std::sin(1e-3 * static_cast<double>(f.tick));
    b.write(c);
  }
  report(state, b.plant()->substeps());
}

}  // namespace

BENCHMARK(BM_PlantTick_Specimen_Default);
BENCHMARK(BM_PlantTick_Bare_Default);
BENCHMARK(BM_PlantTick_Specimen_Substeps)->Arg(2)->Arg(4)->Arg(5)->Arg(10);
BENCHMARK(BM_SimBackendCycle);

BENCHMARK_MAIN();
