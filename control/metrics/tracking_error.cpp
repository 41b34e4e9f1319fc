#include "control/metrics/tracking_error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace shake::control::metrics {

TrackingError tracking_error(const Eigen::Ref<const Eigen::VectorXd>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& achieved) {
  if (target.size() == 0 || target.size() != achieved.size()) {
    throw std::invalid_argument("tracking error: target has " + std::to_string(target.size()) +
                                " samples, achieved " + std::to_string(achieved.size()));
  }
  const double n = static_cast<double>(target.size());
  TrackingError e;
  e.rmse_abs = std::sqrt((target - achieved).squaredNorm() / n);
  const double rms_target = std::sqrt(target.squaredNorm() / n);
  e.rmse_rel = rms_target > 0.0 ? e.rmse_abs / rms_target : 0.0;
  e.peak_target = target.cwiseAbs().maxCoeff();
  e.peak_achieved = achieved.cwiseAbs().maxCoeff();
  e.peak_error_rel = e.peak_target > 0.0 ? (e.peak_achieved - e.peak_target) / e.peak_target : 0.0;
  return e;
}

}  // namespace shake::control::metrics
