// Pre-run check of a drive against the rig's limits.
//
// The drive is DOF-space displacement (m; rad for a rotational channel), samples x channels in
// the order of RigConfig::channels. Velocity and acceleration come from central differences
// on the circular drive (the FFT model of the iteration is circular and the drive is padded
// with quiet ends):  v_i = (d_i+1 - d_i-1) fs / 2,  a_i = (d_i+1 - 2 d_i + d_i-1) fs^2.
// For a 20 Hz component at 1 kHz they read low by under 0.3 %.
//
// Valve command (no-load estimate): an actuator whose line of action is u at r from the
// platform COM moves at  v_act = u . v + (r x u) . omega;  at full opening and no load the
// valve passes Q = Kq sqrt(Ps), Kq = Q_rated / sqrt(dP_rated), so the piston moves at
// v0 = Kq sqrt(Ps) / A and the command is  v_act / v0.  Load pressure only raises it, so
// this is a lower bound on the real command.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/signal/spectra.hpp"

namespace shake::control::iterate {

enum class LimitQuantity : std::uint8_t { Displacement, Velocity, Acceleration, ValveCommand };
const char* limit_quantity_name(LimitQuantity q);

struct LimitItem {
  std::string channel;  ///< channel name ("X1"), or actuator name for a valve command
  LimitQuantity quantity = LimitQuantity::Displacement;
  const char* unit = "";  ///< of peak and limit: m, rad, m/s, rad/s, g, "" (valve)
  double peak = 0.0;      ///< largest |value| over the drive
  double limit = 0.0;
  double margin_percent = 0.0;  ///< (limit - peak) / limit * 100; negative when exceeded
  Eigen::Index sample = 0;      ///< where the peak is
  [[nodiscard]] bool exceeded() const { return peak > limit; }
};

struct LimitReport {
  std::vector<LimitItem> items;  ///< every channel, quantity and actuator checked
  double fit_scale = 1.0;        ///< largest factor <= 1 that brings every peak within its limit
  [[nodiscard]] bool ok() const;
  [[nodiscard]] std::vector<LimitItem> exceeded() const;
  /// One clause per exceeded item: "X1 velocity 0.93 m/s > 0.8 m/s (margin -16.3 %)".
  [[nodiscard]] std::string describe() const;
};

class DriveLimits {
 public:
  /// Precomputes the channel -> actuator velocity map; throws std::invalid_argument for a rig
  /// whose valve or actuator data cannot give a no-load velocity.
  explicit DriveLimits(const config::RigConfig& rig);

  /// drive: samples x channels (at least 3 samples). Throws std::invalid_argument on a wrong
  /// channel count.
  [[nodiscard]] LimitReport check(const TimeSignals& drive) const;

  [[nodiscard]] double no_load_velocity_mps() const { return v0_; }

 private:
  struct Channel {
    std::string name;
    bool rotational = false;
    double displacement_limit = 0.0;
    double velocity_limit = 0.0;  ///< 0: not limited
    double acceleration_limit_g = 0.0;
  };
  std::vector<Channel> channels_;
  std::vector<std::string> actuators_;
  Eigen::MatrixXd valve_per_velocity_;  ///< actuators x channels: command per unit DOF velocity
  double fs_hz_ = 1000.0;
  double gravity_ = 9.80665;
  double valve_limit_ = 0.95;
  double v0_ = 0.0;
};

}  // namespace shake::control::iterate
