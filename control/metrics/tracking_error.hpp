// Time-domain tracking error of one channel (ALGORITHM.md, Eqs. 69-70 corrected):
//
//   RMSE_abs = RMS(r - c)                  (unit of the signals, g)
//   RMSE_rel = RMS(r - c) / RMS(r)         (fraction; the paper's mean{c} is ~0 for a quake)
//   peak error = (max|c| - max|r|) / max|r|   (signed: > 0 overshoots the target's peak)
#pragma once

#include <Eigen/Core>

namespace shake::control::metrics {

struct TrackingError {
  double rmse_abs = 0.0;
  double rmse_rel = 0.0;  ///< 0 when the target is all zero
  double peak_target = 0.0;
  double peak_achieved = 0.0;
  double peak_error_rel = 0.0;  ///< 0 when the target is all zero
};

/// target and achieved: equal-length samples of one channel. Throws std::invalid_argument on a
/// length mismatch or an empty signal.
TrackingError tracking_error(const Eigen::Ref<const Eigen::VectorXd>& target,
                             const Eigen::Ref<const Eigen::VectorXd>& achieved);

}  // namespace shake::control::metrics
