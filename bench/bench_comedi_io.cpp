// I/O cost of one servo tick on the Comedi backend, on the emulated boards with a modelled
// cost per driver call and per channel (tests/comedi_emulator, SHAKE_EMU_COST): the backend's
// batched I/O (one comedi_do_insnlist per device and direction: 4 calls) against the
// per-channel sketch it replaced (one comedi_data_read / comedi_data_write per channel: 66
// calls). The model, stated as an assumption (no board here to measure): 2 us of kernel entry
// and comedi dispatch per call, 5 us per software-timed channel (the PCI-6225 converts at
// 250 kS/s, 4 us, plus settling); zero cost gives the software overhead alone.
// DAQ pacing (BM_DaqPacedTick, `pacing: daq`): the 49 inputs are one hardware-timed scan,
// converted by the board while the CPU sleeps; the tick waits for it (ppoll), reads it
// (read), and reads the DIO word and writes the outputs by instruction lists. Same model: 2 us
// per driver call (ppoll and read included), 5 us per software-timed channel (the outputs and
// the DIO word), nothing per scanned channel. The board scans on its own clock (the emulator's
// `wall` scan clock, a thread), so a tick takes the 1 ms period in real time; the CPU time is
// the servo thread's own (Google Benchmark's per-thread CPU clock), which excludes the wait.
// Run it as is: it re-executes itself with the emulator preloaded.
#include <benchmark/benchmark.h>
#include <comedilib.h>
#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "comedi_emulator/emu_control.h"
#include "config/load.hpp"
#include "hal/comedi_backend.hpp"

namespace {

using shake::hal::ComediBackend;

const std::string kRig = std::string(SHAKE_SOURCE_DIR) + "/config/comedi-emulated.yaml";

void restart_boards(double ioctl_us, double chan_us, const char* scan_clock = "tick") {
  setenv("SHAKE_EMU_SCAN_CLOCK", scan_clock, 1);
  const std::string cost =
      "ioctl_us=" + std::to_string(ioctl_us) + ",chan_us=" + std::to_string(chan_us);
  setenv("SHAKE_EMU_COST", cost.c_str(), 1);
  setenv("SHAKE_EMU_RIG", kRig.c_str(), 1);
  setenv("SHAKE_EMU_PLANT", "0", 1);
  reinterpret_cast<shake_emu_reset_fn>(dlsym(RTLD_DEFAULT, "shake_emu_reset"))("");
}

void BM_BatchedTick(benchmark::State& state) {
  restart_boards(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  const auto rig = shake::config::load_rig_config_or_throw(kRig);
  ComediBackend b;
  if (auto err = b.configure(rig)) {
    state.SkipWithError(err->c_str());
    return;
  }
  (void)b.activate();
  shake::hal::SensorFrame s;
  shake::hal::CommandFrame c;
  c.actuators = 16;
  for (auto _ : state) {
    b.read(s);
    b.write(c);
    benchmark::DoNotOptimize(s);
  }
  state.counters["ioctls"] = b.io_stats().ioctls_per_tick;
}

/// pacing: daq: the wait for the board's scan, the read from its buffer, the output lists.
void BM_DaqPacedTick(benchmark::State& state) {
  restart_boards(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)), "wall");
  auto rig = shake::config::load_rig_config_or_throw(kRig);
  rig.backend.comedi.pacing = shake::config::ComediPacing::Daq;
  ComediBackend b;
  if (auto err = b.configure(rig)) {
    state.SkipWithError(err->c_str());
    return;
  }
  (void)b.activate();
  shake::hal::SensorFrame s;
  shake::hal::CommandFrame c;
  c.actuators = 16;
  std::uint64_t skipped = 0;
  for (auto _ : state) {
    skipped += b.wait_next_period().skipped;
    b.read(s);
    b.write(c);
    benchmark::DoNotOptimize(s);
  }
  state.counters["ioctls"] = b.io_stats().ioctls_per_tick;  // system calls into the driver
  state.counters["skipped"] = static_cast<double>(skipped);
  if (b.state() != shake::hal::State::Active) state.SkipWithError(b.last_error().c_str());
}

/// The sketch's tick: every channel its own call.
void BM_PerChannelTick(benchmark::State& state) {
  restart_boards(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  const auto rig = shake::config::load_rig_config_or_throw(kRig);
  const auto& m = rig.backend.comedi;
  comedi_t* ao0 = comedi_open("/dev/comedi0");
  comedi_t* ao1 = comedi_open("/dev/comedi1");
  comedi_t* ai = comedi_open("/dev/comedi2");
  if (ao0 == nullptr || ao1 == nullptr || ai == nullptr) {
    state.SkipWithError("the emulated boards did not open");
    return;
  }
  std::vector<unsigned> inputs;
  for (const auto* list : {&m.displacement_inputs, &m.pressure_inputs, &m.acceleration_inputs}) {
    for (const auto& ch : *list) inputs.push_back(static_cast<unsigned>(ch.channel));
  }
  inputs.push_back(static_cast<unsigned>(m.supply_pressure_input.channel));
  lsampl_t raw = 0;
  std::uint64_t calls = 0;
  for (auto _ : state) {
    for (unsigned ch : inputs) comedi_data_read(ai, 0, ch, 0, AREF_GROUND, &raw);
    for (unsigned ch = 0; ch < 8; ++ch) comedi_data_write(ao0, 1, ch, 0, AREF_GROUND, 32768);
    for (unsigned ch = 0; ch < 8; ++ch) comedi_data_write(ao1, 1, ch, 0, AREF_GROUND, 32768);
    comedi_data_write(ai, 1, 0, 0, AREF_GROUND, 32768);
    calls = inputs.size() + 17;
    benchmark::DoNotOptimize(raw);
  }
  state.counters["ioctls"] = static_cast<double>(calls);
  comedi_close(ao0);
  comedi_close(ao1);
  comedi_close(ai);
}

// {ioctl_us, chan_us}: the software alone, then the modelled NI board.
BENCHMARK(BM_BatchedTick)->Args({0, 0})->Args({2, 5})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PerChannelTick)->Args({0, 0})->Args({2, 5})->Unit(benchmark::kMicrosecond);
// 2000 ticks of the 1 ms scan clock: 2 s of real time per run.
BENCHMARK(BM_DaqPacedTick)
    ->Args({0, 0})
    ->Args({2, 5})
    ->Iterations(2000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (dlsym(RTLD_DEFAULT, "shake_emu_reset") == nullptr) {
    setenv("LD_PRELOAD", SHAKE_COMEDI_EMULATOR, 1);
    execv("/proc/self/exe", argv);
    return 127;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
