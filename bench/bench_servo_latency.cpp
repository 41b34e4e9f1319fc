// bench_servo_latency: the servo runner at 1 kHz in SCHED_FIFO, its wake-up latency printed in
// the units (microseconds) and layout of `cyclictest -m -p80 -i1000 -q`, plus p99 and missed
// deadlines, so that the two can be compared run for run. A plain main(), not Google Benchmark:
// the quantity is a latency distribution over wall time, not a per-iteration cost.
//
//   bench_servo_latency [--seconds S] [--priority P] [--interval US] [--cpu N] [--require]
//                       [--load sim|none] [--config RIG.yaml] [--histfile PATH]
//                       [--compare CYCLICTEST_HISTFILE]
//
// --seconds defaults to 10 (or $SHAKE_BENCH_SECONDS). --load sim (default) runs the real tick
// of the simulated backend: sensors of the plant -> servo law (Hold) -> plant step with the
// shipped rig config/sim.yaml (or --config); --load none measures the bare loop, as cyclictest
// does. Side by side (one after the other, same histogram range of 10 ms):
//   cyclictest -m -p80 -i1000 -q -D 10 -h 10000 --histfile=/tmp/cyclictest.hist
//   bench_servo_latency --seconds 10 --priority 80 --compare /tmp/cyclictest.hist
// or at the same time on different CPUs, so both see the same background load:
//   cyclictest -m -p80 -i1000 -q -D 10 -a 0 -h 10000 --histfile=/tmp/cyclictest.hist &
//   bench_servo_latency --seconds 10 --cpu 1 --histfile /tmp/servo.hist; wait
// cyclictest prints no percentile itself; its p99 is taken from that histogram file with the
// same nearest-rank rule as ours (overflows count, a rank among them reports Max).
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "config/load.hpp"
#include "control/servo/servo_controller.hpp"
#include "daemon/rt/rt_runner.hpp"
#include "plant_sim/plant.hpp"

namespace {

using namespace shake::daemon::rt;

struct Args {
  double seconds = 10.0;
  int priority = 80;
  int interval_us = 1000;
  int cpu = -1;
  bool require = false;
  std::string load = "sim";
  std::string histfile;
  std::string compare;
  std::string config = std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml";
};

std::optional<Args> parse(int argc, char** argv) {
  Args a;
  if (const char* env = std::getenv("SHAKE_BENCH_SECONDS")) a.seconds = std::atof(env);
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const bool has_value = i + 1 < argc;
    if (k == "--require") {
      a.require = true;
    } else if (k == "--seconds" && has_value) {
      a.seconds = std::atof(argv[++i]);
    } else if (k == "--priority" && has_value) {
      a.priority = std::atoi(argv[++i]);
    } else if (k == "--interval" && has_value) {
      a.interval_us = std::atoi(argv[++i]);
    } else if (k == "--cpu" && has_value) {
      a.cpu = std::atoi(argv[++i]);
    } else if (k == "--load" && has_value) {
      a.load = argv[++i];
    } else if (k == "--histfile" && has_value) {
      a.histfile = argv[++i];
    } else if (k == "--config" && has_value) {
      a.config = argv[++i];
    } else if (k == "--compare" && has_value) {
      a.compare = argv[++i];
    } else {
      std::fprintf(stderr, "bench_servo_latency: unknown or incomplete option '%s'\n", k.c_str());
      return std::nullopt;
    }
  }
  if (a.seconds <= 0 || a.interval_us <= 0 || a.priority < 1 || a.priority > 99 ||
      (a.load != "sim" && a.load != "none")) {
    std::fprintf(stderr,
                 "bench_servo_latency: need --seconds > 0, --interval > 0, "
                 "--priority 1..99, --load sim|none\n");
    return std::nullopt;
  }
  return a;
}

// The simulated backend's tick: sample the plant, run the servo law, step the plant.
class SimLoad {
 public:
  explicit SimLoad(const shake::config::RigConfig& rig)
      : plant_(rig, shake::plant::PlantOptions{rig.hydraulics.supply_pressure_pa, false, 0}),
        servo_(rig),
        n_(static_cast<std::size_t>(plant_.actuator_count())),
        d_(n_),
        p_(n_),
        a_(n_),
        valve_(n_, 0.0) {
    sample();
    servo_.arm();  // Hold at the rest pose
  }
  void operator()() noexcept {
    sample();
    servo_.tick(shake::control::servo::SensorView{d_, p_, a_}, command_, valve_);
    plant_.step(valve_);
  }

 private:
  void sample() noexcept {
    shake::plant::SensorOutputs out{d_, p_, a_, 0.0};
    plant_.sample(out);
  }
  shake::plant::Plant plant_;
  shake::control::servo::ServoController servo_;
  shake::control::servo::RigCommand command_{};
  std::size_t n_;
  std::vector<double> d_, p_, a_, valve_;
};

struct BenchTick {
  SimLoad* load = nullptr;
  std::atomic<std::int64_t> last_latency_ns{0};
  std::atomic<long> tid{0};
  void operator()(const TickInfo& info) noexcept {
    if (info.tick == 0) tid.store(static_cast<long>(syscall(SYS_gettid)));
    last_latency_ns.store(info.wake_ns - info.scheduled_ns, std::memory_order_relaxed);
    if (load != nullptr) (*load)();
  }
};

long us(double ns) {
  return std::lround(ns / 1000.0);
}
long us(std::int64_t ns) {
  return static_cast<long>(ns / 1000);
}  // truncates like cyclictest

// A cyclictest -h histogram file: per-us counts, overflows, and its own min/avg/max.
struct CyclictestHistogram {
  std::vector<std::uint64_t> counts;
  std::uint64_t overflows = 0;
  long min_us = 0, avg_us = 0, max_us = 0;
};

std::optional<CyclictestHistogram> read_cyclictest(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  CyclictestHistogram h;
  std::string line;
  const auto field = [&line](const char* key, auto& value) {
    const std::string k = std::string("# ") + key + ":";
    if (line.rfind(k, 0) == 0) std::istringstream(line.substr(k.size())) >> value;
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      field("Histogram Overflows", h.overflows);
      field("Min Latencies", h.min_us);
      field("Avg Latencies", h.avg_us);
      field("Max Latencies", h.max_us);
      continue;
    }
    std::istringstream row(line);
    std::size_t bucket = 0;
    std::uint64_t count = 0;
    if (row >> bucket >> count) {
      if (h.counts.size() <= bucket) h.counts.resize(bucket + 1, 0);
      h.counts[bucket] = count;
    }
  }
  return h;
}

// Nearest-rank p99 in us over in-range counts plus overflows (an overflow rank reports max).
long p99_us(const std::vector<std::uint64_t>& counts, std::uint64_t overflows, long max_us) {
  std::vector<std::uint64_t> all(counts);
  all.push_back(overflows);
  return static_cast<long>(histogram_quantile(all, 1000, 0.99, max_us * 1000) / 1000);
}

void write_histfile(const std::string& path, const LatencyStats::Histogram::Counts& counts,
                    const LatencySnapshot& s) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "bench_servo_latency: cannot write %s\n", path.c_str());
    return;
  }
  std::fprintf(f, "# Histogram\n");
  std::uint64_t total = 0;
  for (std::size_t b = 0; b + 1 < counts.size(); ++b) {
    std::fprintf(f, "%06zu %06lu\n", b, static_cast<unsigned long>(counts[b]));
    total += counts[b];
  }
  std::fprintf(f, "# Total: %09lu\n", static_cast<unsigned long>(total));
  std::fprintf(f, "# Min Latencies: %05ld\n", us(s.wakeup.min_ns));
  std::fprintf(f, "# Avg Latencies: %05ld\n", us(s.wakeup.avg_ns));
  std::fprintf(f, "# Max Latencies: %05ld\n", us(s.wakeup.max_ns));
  std::fprintf(f, "# Histogram Overflows: %05lu\n", static_cast<unsigned long>(counts.back()));
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  const auto args = parse(argc, argv);
  if (!args) return 2;

  std::unique_ptr<SimLoad> load;
  if (args->load == "sim") {
    const auto rig = shake::config::load_rig_config(args->config);
    if (!rig.ok()) {
      for (const auto& e : rig.errors) std::fprintf(stderr, "%s\n", e.str().c_str());
      return 1;
    }
    load = std::make_unique<SimLoad>(*rig.rig);
  }
  BenchTick tick;
  tick.load = load.get();

  RunnerOptions options;
  options.realtime.priority = args->priority;
  options.realtime.cpu = args->cpu;
  options.realtime.require = args->require;
  options.hardening.require = args->require;
  options.timing.period_ns = static_cast<std::int64_t>(args->interval_us) * 1000;
  options.timing.max_consecutive_misses = 1'000'000;  // measure, never fault
  RtRunner<BenchTick> runner(options, tick);
  const RtReport report = runner.start();
  for (const auto& w : report.warnings) std::fprintf(stderr, "# warning: %s\n", w.c_str());
  if (!report.ok()) {
    std::fprintf(stderr, "bench_servo_latency: %s\n", report.refusal.c_str());
    return 1;
  }
  for (const auto& g : report.granted) {
    if (g.find("cpu_dma_latency") != std::string::npos)
      std::printf("# /dev/cpu_dma_latency set to 0us\n");
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(args->seconds));
  runner.stop();

  const LatencySnapshot s = runner.status();  // final: the loop has stopped
  std::printf("T: 0 (%5ld) P:%2d I:%d C:%7lu Min:%7ld Act:%5ld Avg:%5ld Max:%8ld\n",
              tick.tid.load(), runner.thread().policy() == SCHED_FIFO ? args->priority : 0,
              args->interval_us, static_cast<unsigned long>(s.ticks), us(s.wakeup.min_ns),
              us(tick.last_latency_ns.load()), us(s.wakeup.avg_ns), us(s.wakeup.max_ns));
  std::printf("# P99 Latencies: %05ld\n", us(s.wakeup.p99_ns));
  std::printf("# Missed deadlines: %05lu\n", static_cast<unsigned long>(s.missed));
  std::printf("# Compute (load %s): Min: %ld Avg: %ld P99: %ld Max: %ld\n", args->load.c_str(),
              us(s.compute.min_ns), us(s.compute.avg_ns), us(s.compute.p99_ns),
              us(s.compute.max_ns));
  if (!args->histfile.empty()) {
    auto counts = std::make_unique<LatencyStats::Histogram::Counts>();
    runner.stats().copy_wakeup_histogram(*counts);
    write_histfile(args->histfile, *counts, s);
  }
  if (!args->compare.empty()) {
    const auto c = read_cyclictest(args->compare);
    if (!c) {
      std::fprintf(stderr, "bench_servo_latency: cannot read %s\n", args->compare.c_str());
      return 1;
    }
    const long c_p99 = p99_us(c->counts, c->overflows, c->max_us);
    std::printf("# cyclictest (%s): Min: %ld Avg: %ld P99: %ld Max: %ld\n", args->compare.c_str(),
                c->min_us, c->avg_us, c_p99, c->max_us);
    const double ratio =
        static_cast<double>(us(s.wakeup.p99_ns)) / static_cast<double>(c_p99 > 0 ? c_p99 : 1);
    std::printf("# P99 ratio servo / cyclictest: %.2f (target <= 1.20)\n", ratio);
  }
  return 0;
}
