// Compute time of the safety monitor per servo tick, 16 actuators of the shipped rig, without
// the plant: every test of control/safety (sensor checks, three parities and 16 observers,
// 16 valve flow models, stroke guard, supply, limits). Each tick is timed on its own
// (CLOCK_MONOTONIC) over readings of a moving rig that agree with each other (no trip: the
// path every normal tick takes), then the servo law and the monitor together.
//   build/bench/bench_safety_monitor [ticks]
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/moving_rig_readings.hpp"
#include "bench/tick_timing.hpp"
#include "config/load.hpp"
#include "control/safety/safety_monitor.hpp"
#include "control/servo/servo_controller.hpp"

using shake::bench::now_ns;

int main(int argc, char** argv) {
  using namespace shake::control;
  const int ticks = argc > 1 ? std::atoi(argv[1]) : 200000;
  const auto rig =
      shake::config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  servo::ServoController servo(rig);
  safety::SafetyMonitor monitor(rig);
  const int n = rig.actuator_count();
  std::vector<double> valve(static_cast<std::size_t>(n));
  shake::bench::MovingRigReadings moving(rig);
  const servo::RigCommand cmd{};
  moving.read(0);
  servo.tick(moving.sensors(), cmd, valve);
  servo.arm();
  std::vector<long long> monitor_t(static_cast<std::size_t>(ticks)), both_t(monitor_t.size());
  int trips = 0;
  for (int tick = 1; tick <= ticks; ++tick) {
    moving.read(tick);
    const long long start = now_ns();
    servo.tick(moving.sensors(), cmd, valve);
    const long long law = now_ns();
    monitor.update(moving.readings(), servo);
    const long long end = now_ns();
    monitor_t[static_cast<std::size_t>(tick - 1)] = end - law;
    both_t[static_cast<std::size_t>(tick - 1)] = end - start;
    if (monitor.trip() != nullptr && trips++ == 0)
      std::printf("tripped: %s at %d\n", safety::fault_name(monitor.trip()->code),
                  monitor.trip()->actuator);
  }
  const double m50 = shake::bench::quantile_us(monitor_t, 0.5),
               m99 = shake::bench::quantile_us(monitor_t, 0.99);
  const double b50 = shake::bench::quantile_us(both_t, 0.5),
               b99 = shake::bench::quantile_us(both_t, 0.99);
  std::printf(
      "safety monitor, %d actuators, %d ticks: median %.2f us, p99 %.2f us; servo law + monitor: "
      "median %.2f us, p99 %.2f us (target p99 <= 5 us); %d ticks tripped\n",
      n, ticks, m50, m99, b50, b99, trips);
  return trips == 0 ? 0 : 1;
}
