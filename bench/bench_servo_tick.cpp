// Compute time of one servo tick for the 16 actuators of the shipped rig, without the plant:
// kinematics, three-variable control, force balance, clamp (control/servo). Each tick is timed
// on its own (CLOCK_MONOTONIC) over recorded-like varying sensor values, so that the median
// and the p99 are per-tick figures, as the RT loop sees them. Target: p99 <= 5 us.
//   build/bench/bench_servo_tick [ticks]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/tick_timing.hpp"
#include "config/load.hpp"
#include "control/servo/drive_buffer.hpp"
#include "control/servo/servo_controller.hpp"

using shake::bench::now_ns;

int main(int argc, char** argv) {
  const int ticks = argc > 1 ? std::atoi(argv[1]) : 200000;
  const auto rig =
      shake::config::load_rig_config_or_throw(std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml");
  shake::control::servo::ServoController servo(rig);
  const int n = rig.actuator_count();
  std::vector<double> l(static_cast<std::size_t>(n)), p(l.size()), a(l.size()), valve(l.size());
  Eigen::MatrixXd drive(4000, 6);
  for (Eigen::Index i = 0; i < drive.rows(); ++i) {
    for (Eigen::Index c = 0; c < 6; ++c) drive(i, c) = 0.01 * std::sin(0.003 * double(i * (c + 1)));
  }
  const shake::control::servo::DriveBuffer buffer(drive, rig.channels, 2, rig.fs_hz);
  shake::control::servo::RigCommand cmd{};
  servo.tick({l, p, a}, cmd, valve);
  servo.arm();
  servo.start_drive();
  std::vector<long long> t(static_cast<std::size_t>(ticks));
  for (int k = 0; k < ticks; ++k) {
    for (int i = 0; i < n; ++i) {  // sensor values that change every tick, as on the rig
      const double s = std::sin(1e-3 * (k + 7 * i));
      l[static_cast<std::size_t>(i)] = 0.01 * s;
      p[static_cast<std::size_t>(i)] = 3e6 + 1e5 * s;
      a[static_cast<std::size_t>(i)] = 0.1 * s;
    }
    buffer.command_at(k % drive.rows(), cmd);
    const long long start = now_ns();
    servo.tick({l, p, a}, cmd, valve);
    t[static_cast<std::size_t>(k)] = now_ns() - start;
  }
  const auto at = [&](double q) { return shake::bench::quantile_us(t, q); };
  std::printf(
      "servo tick, %d actuators, %d ticks: median %.2f us, p99 %.2f us, max %.2f us "
      "(target p99 <= 5 us)\n",
      n, ticks, at(0.5), at(0.99), at(1.0));
  return valve[0] == 12345.0 ? 1 : 0;  // keeps the result observable
}
