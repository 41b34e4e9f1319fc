#include "control/reference/motion_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "control/signal/integrate.hpp"

namespace shake::control {
namespace {

struct Peaks {
  double a = 0.0, v = 0.0, d = 0.0;
};

Peaks peaks_of(const TimeSignals& a_g, double fs_hz, double gravity) {
  const TimeSignals v = integrate(a_g * gravity, 1.0 / fs_hz);
  const TimeSignals d = integrate(v, 1.0 / fs_hz);
  return {a_g.cwiseAbs().maxCoeff(), v.cwiseAbs().maxCoeff(), d.cwiseAbs().maxCoeff()};
}

double ratio_of(const Peaks& p, const ChannelFit& f) {
  if (f.rotation) return p.d / f.limit_displacement_m;
  return std::max({p.a / f.limit_g, p.v / f.limit_velocity_mps, p.d / f.limit_displacement_m});
}

const config::ChannelConfig& find_channel(const config::RigConfig& rig, const std::string& name) {
  for (const auto& c : rig.channels)
    if (c.name == name) return c;
  throw std::invalid_argument("check_motion: channel " + name + " is not a channel of the rig");
}

}  // namespace

bool MotionCheck::fits() const {
  return std::all_of(channels.begin(), channels.end(),
                     [](const ChannelFit& c) { return c.fits(); });
}

std::string MotionCheck::report() const {
  std::string out;
  char line[400];
  for (const auto& c : channels) {
    if (c.rotation) {
      std::snprintf(line, sizeof line,
                    "%s: peak %.3f rad/s^2 / %.4f rad/s / %.5f rad (limit %.5f rad)",
                    c.channel.c_str(), c.peak_g, c.peak_velocity_mps, c.peak_displacement_m,
                    c.limit_displacement_m);
    } else {
      std::snprintf(line, sizeof line,
                    "%s: peak %.3f g / %.3f m/s / %.4f m (limits %.3f g / %.3f m/s / %.4f m)",
                    c.channel.c_str(), c.peak_g, c.peak_velocity_mps, c.peak_displacement_m,
                    c.limit_g, c.limit_velocity_mps, c.limit_displacement_m);
    }
    out += line;
    if (c.fits()) {
      std::snprintf(line, sizeof line, ": fits (%.1f %% of the tightest limit)\n",
                    100.0 * c.worst_ratio);
      out += line;
      continue;
    }
    // One decimal: a ratio of 1.004 is not "0 % over".
    std::snprintf(line, sizeof line, ": does NOT fit, %.1f %% over", 100.0 * (c.worst_ratio - 1.0));
    out += line;
    out += '\n';
  }
  return out;
}

MotionCheck check_motion(const Reference& reference, const config::RigConfig& rig) {
  MotionCheck check;
  const double fs = reference.fs_hz, gravity = rig.gravity_mps2;
  for (std::size_t c = 0; c < reference.channels.size(); ++c) {
    const auto& channel = find_channel(rig, reference.channels[c]);
    ChannelFit fit;
    fit.channel = channel.name;
    fit.rotation = config::is_rotation(channel.dof);
    if (fit.rotation) {
      fit.limit_g = fit.limit_velocity_mps = std::numeric_limits<double>::infinity();
      fit.limit_displacement_m = rig.limits.rotation_rad;
    } else {
      const auto axis = static_cast<std::size_t>(channel.dof);
      fit.limit_g = rig.limits.acceleration_g[axis];
      fit.limit_velocity_mps = rig.limits.velocity_mps[axis];
      fit.limit_displacement_m = rig.limits.displacement_m[axis];
    }
    const TimeSignals a = reference.g.col(static_cast<Eigen::Index>(c));
    const Peaks p = peaks_of(a, fs, fit.rotation ? 1.0 : gravity);
    fit.peak_g = p.a, fit.peak_velocity_mps = p.v, fit.peak_displacement_m = p.d;
    fit.worst_ratio = ratio_of(p, fit);
    check.channels.push_back(fit);
  }
  return check;
}

}  // namespace shake::control
