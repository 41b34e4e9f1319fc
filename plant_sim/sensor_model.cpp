#include "plant_sim/sensor_model.hpp"

#include <limits>

namespace shake::plant {

namespace {
constexpr std::size_t kind_index(config::SensorKind k) {
  return static_cast<std::size_t>(k);
}
}  // namespace

SensorModel::SensorModel(const config::SensorsConfig& s, int actuators, std::uint64_t seed,
                         double accelerometer_gain)
    : noise_(seed), last_(static_cast<std::size_t>(3 * actuators), 0.0) {
  gain_[kind_index(config::SensorKind::Acceleration)] = accelerometer_gain;
  const config::SensorChannelConfig* ch[3] = {&s.displacement, &s.pressure, &s.acceleration};
  for (std::size_t k = 0; k < 3; ++k) {
    adc_[k] = Converter{ch[k]->range, ch[k]->bits};
    noise_rms_[k] = ch[k]->noise_rms;
  }
}

double SensorModel::read(int actuator, config::SensorKind kind, double truth, FaultState& faults) {
  const std::size_t k = kind_index(kind);
  const SensorFault& f = faults.sensor(actuator, kind);
  const double noisy = gain_[k] * truth + f.bias + noise_rms_[k] * noise_.normal();
  double& last = last_[static_cast<std::size_t>(actuator) * 3 + k];
  if (f.dropout) {
    switch (f.mode) {
      case config::DropoutMode::Stuck:
        return last;
      case config::DropoutMode::NaN:
        return std::numeric_limits<double>::quiet_NaN();
      case config::DropoutMode::Zero:
        return 0.0;
      case config::DropoutMode::FullScale:
        return adc_[k].quantise(adc_[k].range);
    }
  }
  last = adc_[k].quantise(noisy);
  return last;
}

void SensorModel::sample(const RigParams& p, const Eigen::VectorXd& x, const Eigen::VectorXd& dx,
                         FaultState& faults, SensorOutputs& out) {
  using config::SensorKind;
  for (int i = 0; i < p.actuator_count(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    const MountedActuator& a = p.actuators[u];
    const Eigen::Index body = p.body_index(a.table);
    const Eigen::Index k = RigParams::actuator_index(i);
    out.displacement_m[u] =
        read(i, SensorKind::Displacement, a.jacobian.dot(x.segment<6>(body)), faults);
    out.pressure_pa[u] = read(i, SensorKind::Pressure, x[k + 2] - x[k + 3], faults);
    const double accel = a.jacobian.dot(dx.segment<6>(body + 6)) / p.gravity_mps2;
    out.acceleration_g[u] = read(i, SensorKind::Acceleration, accel, faults);
  }
  const std::size_t pk = kind_index(SensorKind::Pressure);
  out.supply_pressure_pa =
      adc_[pk].quantise(x[RigParams::supply_index()] + noise_rms_[pk] * noise_.normal());
}

}  // namespace shake::plant
