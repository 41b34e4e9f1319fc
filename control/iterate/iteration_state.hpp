// The complete state of a drive-iteration campaign, as plain data.
//
// Everything the spectral core (spectral_iteration.hpp) needs to continue a campaign lives here,
// so that state_file.hpp can write it to disk and read it back after a daemon restart. Spectra
// are channels x lines in the units of RealFft::forward (unnormalised DFT of the time signal).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "config/rig_config.hpp"
#include "control/servo/run_kind.hpp"
#include "control/signal/spectra.hpp"

namespace shake::control::iterate {

/// What the next table run is for (control/servo/run_kind.hpp): a learning run probes the plant
/// with a small step, a control run plays the corrected drive. The traditional method only has
/// control runs; the other kinds never occur here.
using control::RunKind;

/// How alpha_k of a line was obtained in the last learning run (Eq. 68 and its safeguards).
enum class GainSource : std::uint8_t {
  None = 0,           ///< no learning run yet, or the line is inactive / frozen
  Nominal = 1,        ///< traditional method: the fixed real gain
  Measured = 2,       ///< Eq. 68 from the learning response
  Clamped = 3,        ///< Eq. 68, then |alpha_k| cut to max_alpha
  NoiseFallback = 4,  ///< learning response at the noise level: alpha_k = learning gain
};

/// What the Broyden step (Eq. 61) did at a line after the last control run.
enum class BroydenOutcome : std::uint8_t {
  None = 0,               ///< no update attempted (first run, traditional, inactive, frozen)
  Updated = 1,            ///< J_k+1 = J_k + (s - J y)(s^H J) / (s^H J y)
  SkippedDegenerate = 2,  ///< |s^H J y| < broyden_min_cos ||s|| ||J y||, or s = 0
  SkippedNoise = 3,       ///< ||y|| at the noise level: the secant pair would teach J noise
};

using LineFlags = Eigen::Array<std::uint8_t, Eigen::Dynamic, 1>;

/// Rows of IterationState::line_fit (sums over the line's secant pairs; real ones in .real()).
inline constexpr Eigen::Index kLineFitUy = 0;        ///< sum u^H y
inline constexpr Eigen::Index kLineFitUu = 1;        ///< sum |u|^2
inline constexpr Eigen::Index kLineFitYy = 2;        ///< sum |y|^2
inline constexpr Eigen::Index kLineFitBandMiss = 3;  ///< sum |y - G_b u|^2, G_b of each pair's run
inline constexpr Eigen::Index kLineFitPairs = 4;     ///< number of pairs
inline constexpr Eigen::Index kLineFitTrust = 5;     ///< t in [1/16, 1]
inline constexpr Eigen::Index kLineFitPrior = 6;     ///< G's prior c0 (D0's gain against rest)
inline constexpr Eigen::Index kLineFitRows = 7;

/// The secant method's per-line fits before any pair: no correction (c = 1), full trust, the
/// FRF as the prior (c0 = 1).
inline Spectra neutral_line_fit(Eigen::Index lines) {
  Spectra fit = Spectra::Zero(kLineFitRows, lines);
  fit.row(kLineFitTrust).setConstant(cplx(1.0, 0.0));
  fit.row(kLineFitPrior).setConstant(cplx(1.0, 0.0));
  return fit;
}

struct IterationState {
  config::IterationMethod method = config::IterationMethod::Adaptive;
  RunKind next_kind = RunKind::Control;  ///< kind of the run whose drive is `planned`
  int iteration = 0;                     ///< k of the planned drive (D_k or Dh_k)
  int learning_runs = 0;                 ///< table runs recorded, by kind
  int control_runs = 0;
  bool has_response = false;  ///< `response` holds C_k of `drive` (false before the first run)

  Spectra reference;       ///< R
  Spectra noise_floor;     ///< expected |N| of a run's background noise per channel and line
  Spectra drive;           ///< D_k: the last control drive played (before the first run: D0)
  Spectra response;        ///< C_k: its measured response
  Spectra planned;         ///< the drive to play next (D_k, Dh_k), before any limit scaling
  LineMatrices impedance;  ///< J_k per line (J0 for the traditional method)
  Eigen::VectorXcd alpha;  ///< alpha_k per line, the last gain used
  LineFlags active;        ///< 1: the line is iterated (in band, reference above noise)
  LineFlags frozen;        ///< 1: ||E|| / ||R|| fell below the tolerance; the line is held
  Eigen::Array<GainSource, Eigen::Dynamic, 1> gain_source;
  Eigen::Array<BroydenOutcome, Eigen::Dynamic, 1> broyden;

  // Secant method only (empty otherwise). The drive is D = J0 U on every line: U is what J0
  // believes the drive produces, so a played step's pair (u = U_k - U_k-1, y = C_k - C_k-1)
  // measures the model error G = H J0 (y = G u) without ever inverting J0. Each band of
  // `band_lines` neighbouring lines shares one G, fitted to every pair so far through the
  // normal equations  band_uu = sum u u^H,  band_yu = sum y u^H  (summed over the band's lines
  // and the runs).
  Spectra model_input;    ///< U of the last control run played (D0: R)
  Spectra model_planned;  ///< U of `planned`
  std::int32_t band_lines = 0;
  LineMatrices band_uu;  ///< n x n per band
  LineMatrices band_yu;  ///< n x n per band
  /// kLineFitRows x lines: per line, what its own pairs say (rows kLineFit*). A band's G
  /// cannot fit lines whose model error turns inside the band (a phase that swings by 180
  /// degrees over 1 Hz): where a scalar of the line's own, G_l = c I with
  /// c = (sum u^H y + lambda c0) / (sum |u|^2 + lambda), explains its pairs clearly better
  /// than the band's G, the line steps with c; and a step that made the line worse halves its
  /// trust t (the step's multiplier), one that worked doubles it back towards 1. c0 is the
  /// line's prior: D0's gain against rest where it explained D0's error, else 1 (the FRF).
  Spectra line_fit;
  /// 1: the bands' sums were carried from a lower level (campaign --levels): the first step
  /// uses the model with gain 1 although this level has no pair yet. Not in the state file:
  /// it only shapes the step computed from a level's first run, before any save.
  std::uint8_t carried_model = 0;

  [[nodiscard]] Eigen::Index channels() const { return reference.rows(); }
  [[nodiscard]] Eigen::Index lines() const { return reference.cols(); }
  [[nodiscard]] int table_runs() const { return learning_runs + control_runs; }
};

}  // namespace shake::control::iterate
