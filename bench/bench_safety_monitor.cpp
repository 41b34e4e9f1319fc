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
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> l(un), p(un), a(un), valve(un), applied(un);
  std::vector<servo::TableKinematics> k;
  for (const auto& t : rig.tables) k.push_back(servo::TableKinematics::from_config(t));
  // The valve opening that gives velocity v (the flow model of control/safety/flow_check.hpp).
  const double kq = rig.actuator.valve.rated_flow_lpm / 60000.0 /
                    std::sqrt(rig.actuator.valve.rated_pressure_drop_pa);
  const double ps = rig.hydraulics.supply_pressure_pa, area = rig.actuator.area_m2;
  // Both tables 10 mm in x and y at 2 Hz from rest; readings and valve commands agree.
  const auto read = [&](int tick) {
    const double t = tick / rig.fs_hz, w = 2 * M_PI * 2.0;
    servo::Vector6 q = servo::Vector6::Zero(), v = q, acc = q;
    q(0) = q(1) = 0.01 * (1 - std::cos(w * t));
    v(0) = v(1) = 0.01 * w * std::sin(w * t);
    acc(0) = acc(1) = 0.01 * w * w * std::cos(w * t) / rig.gravity_mps2;
    for (std::size_t tb = 0; tb < k.size(); ++tb) {
      const servo::ActuatorVector lt = k[tb].jacobian * q, at = k[tb].jacobian * acc;
      const servo::ActuatorVector vt = k[tb].jacobian * v;
      for (int j = 0; j < k[tb].actuators; ++j) {
        const auto i = tb * 8 + static_cast<std::size_t>(j);
        l[i] = lt(j) + 1e-6 * std::sin(0.37 * tick + static_cast<double>(i));
        a[i] = at(j) + 1e-3 * std::sin(0.91 * tick + static_cast<double>(i));
        p[i] = 3e6 + 1e5 * std::sin(0.05 * tick + static_cast<double>(i));
        applied[i] = vt(j) * area / (kq * std::sqrt(ps - std::copysign(1.0, vt(j)) * p[i]));
      }
    }
  };
  // The monitor reads `applied` (what the valves do), not the law's output: the law here holds
  // a pose while the readings move, as no plant would let it.
  safety::Readings r;
  r.displacement_m = l;
  r.pressure_pa = p;
  r.acceleration_g = a;
  r.valve = applied;
  r.supply_target_pa = rig.hydraulics.supply_pressure_pa;
  const servo::RigCommand cmd{};
  read(0);
  servo.tick({l, p, a}, cmd, valve);
  servo.arm();
  std::vector<long long> monitor_t(static_cast<std::size_t>(ticks)), both_t(monitor_t.size());
  int trips = 0;
  for (int tick = 1; tick <= ticks; ++tick) {
    read(tick);
    r.supply_pa = rig.hydraulics.supply_pressure_pa + 1e4 * std::sin(0.13 * tick);
    const long long start = now_ns();
    servo.tick({l, p, a}, cmd, valve);
    const long long law = now_ns();
    monitor.update(r, servo);
    const long long end = now_ns();
    monitor_t[static_cast<std::size_t>(tick - 1)] = end - law;
    both_t[static_cast<std::size_t>(tick - 1)] = end - start;
    if (monitor.trip() != nullptr && trips++ == 0)
      std::printf("tripped: %s at %d\n", safety::fault_name(monitor.trip()->code),
                  monitor.trip()->actuator);
  }
  const double m50 = shake::bench::quantile_us(monitor_t, 0.5), m99 = shake::bench::quantile_us(monitor_t, 0.99);
  const double b50 = shake::bench::quantile_us(both_t, 0.5), b99 = shake::bench::quantile_us(both_t, 0.99);
  std::printf(
      "safety monitor, %d actuators, %d ticks: median %.2f us, p99 %.2f us; servo law + monitor: "
      "median %.2f us, p99 %.2f us (target p99 <= 5 us); %d ticks tripped\n",
      n, ticks, m50, m99, b50, b99, trips);
  return trips == 0 ? 0 : 1;
}
