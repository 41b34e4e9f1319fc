#include "daemon/jobs/servo_response.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "control/servo/servo_controller.hpp"
#include "control/signal/fft.hpp"
#include "daemon/jobs/sim_servo_loop.hpp"

namespace shake::daemon {

std::vector<SineResponse> measure_dof_response(const config::RigConfig& rig,
                                               const DofResponseSpec& spec) {
  std::vector<SineResponse> out;
  const double dt = 1.0 / rig.fs_hz;
  const auto t = static_cast<std::size_t>(spec.table);
  const int d = static_cast<int>(spec.dof);
  for (double f : spec.f_hz) {
    SimServoLoop loop(rig);
    loop.pressurise_and_drive();
    control::servo::RigCommand cmd{};

    const double w = 2 * std::numbers::pi * f;
    const double period = 1.0 / f;
    const double ramp_s = spec.ramp_cycles * period;
    const double start_s = ramp_s + period;
    const double end_s = start_s + spec.measure_cycles * period;
    const auto ticks = static_cast<int>(std::ceil(end_s / dt));
    std::complex<double> measured = 0, commanded = 0;
    const double q0 = loop.servo.telemetry(spec.table).q(d);
    for (int i = 0; i < ticks; ++i) {
      const double time = i * dt;
      // Raised-cosine envelope and its derivatives, so the feed-forward sees a smooth start.
      double e = 1, de = 0, dde = 0;
      if (time < ramp_s) {
        const double s = std::numbers::pi * time / ramp_s;
        e = 0.5 * (1 - std::cos(s));
        de = 0.5 * std::numbers::pi / ramp_s * std::sin(s);
        dde = 0.5 * std::pow(std::numbers::pi / ramp_s, 2) * std::cos(s);
      }
      const double sn = std::sin(w * time), cs = std::cos(w * time);
      for (std::size_t k = 0; k < static_cast<std::size_t>(loop.servo.tables()); ++k) {
        if (!spec.all_tables && k != t) continue;
        cmd[k].q(d) = spec.amplitude_m * e * sn;
        cmd[k].v(d) = spec.amplitude_m * (de * sn + e * w * cs);
        cmd[k].a(d) = spec.amplitude_m * (dde * sn + 2 * de * w * cs - e * w * w * sn);
      }
      loop.tick(cmd);
      if (time >= start_s) {
        const std::complex<double> phasor = std::polar(1.0, -w * time);
        measured += (loop.servo.telemetry(spec.table).q(d) - q0) * phasor;
        commanded += cmd[t].q(d) * phasor;
      }
    }
    const std::complex<double> h = measured / commanded;
    out.push_back({f, std::abs(h), std::arg(h) * 180.0 / std::numbers::pi});
  }
  return out;
}

BandwidthFigures bandwidth_of(const std::vector<SineResponse>& response) {
  BandwidthFigures b;
  if (response.empty()) return b;
  const double ref = response.front().gain;
  const double threshold = ref / std::sqrt(2.0);
  double peak = ref;
  b.bandwidth_hz = response.back().f_hz;  // not reached within the measured range
  for (std::size_t i = 0; i < response.size(); ++i) {
    peak = std::max(peak, response[i].gain);
    if (i > 0 && response[i].gain < threshold) {
      const auto& a = response[i - 1];
      const auto& c = response[i];
      const double s = (a.gain - threshold) / (a.gain - c.gain);
      b.bandwidth_hz = a.f_hz + s * (c.f_hz - a.f_hz);
      break;
    }
  }
  b.peaking_db = 20 * std::log10(peak / ref);
  return b;
}

std::array<double, 3> high_frequency_ratio(const config::RigConfig& rig, double peak_g,
                                           double seconds) {
  SimServoLoop loop(rig);
  loop.pressurise_and_drive();
  control::servo::RigCommand cmd{};
  const auto n = static_cast<Eigen::Index>(seconds * rig.fs_hz);
  Eigen::MatrixXd acc(n, 3);
  const double freqs[] = {1.0, 3.0, 7.0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rig.fs_hz;
    const double env = std::pow(std::sin(std::numbers::pi * t / seconds), 2);
    for (int d = 0; d < 3; ++d) {
      double q = 0, v = 0, a = 0;
      for (double f : freqs) {
        const double w = 2 * std::numbers::pi * f;
        const double amp = peak_g * rig.gravity_mps2 / (3 * w * w);  // each sine a third of it
        q += amp * env * std::sin(w * t);
        v += amp * env * w * std::cos(w * t);
        a -= amp * env * w * w * std::sin(w * t);
      }
      for (std::size_t k = 0; k < static_cast<std::size_t>(loop.servo.tables()); ++k) {
        // Tables in anti-phase: the specimen's bearings are worked hardest.
        const double sign = k % 2 == 0 ? 1.0 : -1.0;
        cmd[k].q(d) = sign * q;
        cmd[k].v(d) = sign * v;
        cmd[k].a(d) = sign * a;
      }
    }
    loop.tick(cmd);
    acc.row(i) = loop.servo.telemetry(0).a.head<3>().transpose();
  }
  control::RealFft fft(n, 3);
  control::Spectra spectrum;
  fft.forward(acc, spectrum);
  std::array<double, 3> ratio{};
  for (int d = 0; d < 3; ++d) {
    double low = 0, high = 0;
    for (Eigen::Index l = 1; l < spectrum.cols(); ++l) {
      const double f = static_cast<double>(l) * rig.fs_hz / static_cast<double>(n);
      (f > 40 ? high : low) += std::norm(spectrum(d, l));
    }
    ratio[static_cast<std::size_t>(d)] = std::sqrt(high / low);
  }
  return ratio;
}

}  // namespace shake::daemon
