#include "control/iterate/drive_limits.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "config/hydraulic_constants.hpp"

namespace shake::control::iterate {

namespace {

Eigen::Vector3d vec(const config::Vec3& v) {
  return {v[0], v[1], v[2]};
}

/// Largest |x_i| and its first index. Two passes: Eigen's indexed maxCoeff is not vectorised.
std::pair<double, Eigen::Index> peak_of(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() == 0) return {0.0, 0};
  const double peak = x.cwiseAbs().maxCoeff();
  Eigen::Index at = 0;
  while (at + 1 < x.size() && std::abs(x[at]) != peak) ++at;
  return {peak, at};
}

LimitItem item(const std::string& channel, LimitQuantity q, const char* unit,
               const Eigen::Ref<const Eigen::VectorXd>& x, double limit) {
  const auto [peak, at] = peak_of(x);
  LimitItem it;
  it.channel = channel;
  it.quantity = q;
  it.unit = unit;
  it.peak = peak;
  it.limit = limit;
  it.margin_percent = (limit - peak) / limit * 100.0;
  it.sample = at;
  return it;
}

}  // namespace

const char* limit_quantity_name(LimitQuantity q) {
  switch (q) {
    case LimitQuantity::Displacement:
      return "displacement";
    case LimitQuantity::Velocity:
      return "velocity";
    case LimitQuantity::Acceleration:
      return "acceleration";
    case LimitQuantity::ValveCommand:
      return "valve command";
  }
  return "?";
}

bool LimitReport::ok() const {
  return std::none_of(items.begin(), items.end(), [](const LimitItem& i) { return i.exceeded(); });
}

std::vector<LimitItem> LimitReport::exceeded() const {
  std::vector<LimitItem> out;
  std::copy_if(items.begin(), items.end(), std::back_inserter(out),
               [](const LimitItem& i) { return i.exceeded(); });
  return out;
}

std::string LimitReport::describe() const {
  std::string text;
  for (const LimitItem& i : exceeded()) {
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%s%s %s %.4g %s > %.4g %s (margin %.1f %%)",
                  text.empty() ? "" : "; ", i.channel.c_str(), limit_quantity_name(i.quantity),
                  i.peak, i.unit, i.limit, i.unit, i.margin_percent);
    text += buf;
  }
  return text;
}

DriveLimits::DriveLimits(const config::RigConfig& rig)
    : fs_hz_(rig.fs_hz), gravity_(rig.gravity_mps2), valve_limit_(rig.limits.valve_command) {
  v0_ = config::no_load_velocity_mps(rig);
  if (!(v0_ > 0.0) || !std::isfinite(v0_)) {
    throw std::invalid_argument(
        "drive limits: the valve and actuator data give no no-load velocity");
  }
  for (const config::ChannelConfig& c : rig.channels) {
    Channel ch;
    ch.name = c.name;
    const int axis = static_cast<int>(c.dof) % 3;
    ch.rotational = static_cast<int>(c.dof) >= 3;
    const auto a = static_cast<std::size_t>(axis);
    if (ch.rotational) {
      ch.displacement_limit = rig.limits.rotation_rad;
    } else {
      ch.displacement_limit = rig.limits.displacement_m[a];
      ch.velocity_limit = rig.limits.velocity_mps[a];
      ch.acceleration_limit_g = rig.limits.acceleration_g[a];
    }
    channels_.push_back(ch);
  }
  const auto n_channels = static_cast<Eigen::Index>(rig.channels.size());
  valve_per_velocity_ = Eigen::MatrixXd::Zero(rig.actuator_count(), n_channels);
  Eigen::Index row = 0;
  for (std::size_t t = 0; t < rig.tables.size(); ++t) {
    for (const config::ActuatorConfig& act : rig.tables[t].actuators) {
      actuators_.push_back(act.name);
      const Eigen::Vector3d u = vec(act.direction);
      const Eigen::Vector3d lever = vec(act.position_m).cross(u);
      for (Eigen::Index c = 0; c < n_channels; ++c) {
        const config::ChannelConfig& ch = rig.channels[static_cast<std::size_t>(c)];
        if (ch.table != static_cast<int>(t)) continue;
        const int axis = static_cast<int>(ch.dof) % 3;
        const double along = static_cast<int>(ch.dof) >= 3 ? lever[axis] : u[axis];
        valve_per_velocity_(row, c) = along / v0_;
      }
      ++row;
    }
  }
}

LimitReport DriveLimits::check(const TimeSignals& drive) const {
  const auto n_channels = static_cast<Eigen::Index>(channels_.size());
  if (drive.cols() != n_channels || drive.rows() < 3) {
    throw std::invalid_argument("drive limits: drive is " + std::to_string(drive.rows()) + " x " +
                                std::to_string(drive.cols()) + ", expected >= 3 samples x " +
                                std::to_string(n_channels) + " channels");
  }
  const Eigen::Index n = drive.rows();
  // Circular neighbours: previous and next sample of every sample.
  TimeSignals prev(n, n_channels);
  TimeSignals next(n, n_channels);
  prev.row(0) = drive.row(n - 1);
  prev.bottomRows(n - 1) = drive.topRows(n - 1);
  next.topRows(n - 1) = drive.bottomRows(n - 1);
  next.row(n - 1) = drive.row(0);
  const TimeSignals velocity = (next - prev) * (0.5 * fs_hz_);
  const TimeSignals accel_g = (next - 2.0 * drive + prev) * (fs_hz_ * fs_hz_ / gravity_);

  LimitReport report;
  for (Eigen::Index c = 0; c < n_channels; ++c) {
    const Channel& ch = channels_[static_cast<std::size_t>(c)];
    report.items.push_back(item(ch.name, LimitQuantity::Displacement, ch.rotational ? "rad" : "m",
                                drive.col(c), ch.displacement_limit));
    if (ch.velocity_limit > 0.0) {
      report.items.push_back(
          item(ch.name, LimitQuantity::Velocity, "m/s", velocity.col(c), ch.velocity_limit));
    }
    if (ch.acceleration_limit_g > 0.0) {
      report.items.push_back(
          item(ch.name, LimitQuantity::Acceleration, "g", accel_g.col(c), ch.acceleration_limit_g));
    }
  }
  const Eigen::MatrixXd valve = velocity * valve_per_velocity_.transpose();  // samples x actuators
  for (Eigen::Index a = 0; a < valve.cols(); ++a) {
    if (valve_per_velocity_.row(a).isZero()) continue;  // no iterated channel moves it
    report.items.push_back(item(actuators_[static_cast<std::size_t>(a)],
                                LimitQuantity::ValveCommand, "", valve.col(a), valve_limit_));
  }
  for (const LimitItem& i : report.items) {
    if (i.peak > i.limit) report.fit_scale = std::min(report.fit_scale, i.limit / i.peak);
  }
  return report;
}

}  // namespace shake::control::iterate
