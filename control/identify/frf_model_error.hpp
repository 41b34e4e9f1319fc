// How wrong is a model FRF for iterating on a rig whose FRF is `actual`, and will the
// traditional iteration converge with it?
//
// With the model's impedance J0 (its regularised inverse, as the iteration uses it) the
// traditional iteration's error obeys, per line (ALGORITHM.md, Eq. 13),
//     E_k+1 = (I - alpha H J0) E_k.
// The eigenvalues of the model error H J0 (1 for an exact model) say it all: a line converges
// for small alpha exactly when they have positive real parts, i.e. a phase error below 90
// degrees, and its asymptotic rate is the spectral radius of I - alpha H J0. The 2-norm is the
// paper's sufficient condition (no transient growth either).
#pragma once

#include <array>
#include <string>

#include "control/identify/frf.hpp"

namespace shake::control {

struct ModelErrorOptions {
  double alpha = 0.1;                        ///< traditional learning gain to judge
  std::array<double, 2> band_hz{0.1, 20.0};  ///< lines compared
  double rcond = 1e-3;                       ///< as in the iteration settings
};

/// Per line in the band (line l of every vector is f_hz[l]).
struct ModelError {
  double alpha = 0.0;
  Eigen::VectorXd f_hz;
  Eigen::VectorXd max_phase_deg;       ///< largest |arg lambda| over the eigenvalues of H J0
  Eigen::VectorXd min_gain, max_gain;  ///< smallest and largest |lambda|
  Eigen::VectorXd radius;              ///< spectral radius of I - alpha H J0 (< 1: converges)
  Eigen::VectorXd norm;                ///< ||I - alpha H J0||_2 (< 1: the paper's condition)

  /// Lines where the iteration grows the error.
  [[nodiscard]] Eigen::Index diverging_lines() const {
    return (radius.array() > 1.0 + 1e-12).count();
  }
  /// Lines where it neither grows nor shrinks some direction (radius 1: rcond dropped it
  /// from J0, so the iteration never corrects it).
  [[nodiscard]] Eigen::Index uncorrected_lines() const {
    return ((radius.array() - 1.0).abs() <= 1e-12).count();
  }
};

/// Throws config::InputError naming `actual_name`/`model_name` when the two FRFs do not share
/// channels and lines, or when no line of either lies in the band.
ModelError model_error(const Frf& actual, const Frf& model, const ModelErrorOptions& options,
                       const std::string& actual_name = "actual FRF",
                       const std::string& model_name = "model FRF");

}  // namespace shake::control
