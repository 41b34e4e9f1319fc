// Drive iteration in the frequency domain: traditional and adaptive complex-Broyden
// (ALGORITHM.md; Zhang et al. 2023, Sec. 4). Per line f, all n channels jointly:
//
//   E_k = R - C_k
//   traditional:  D_0 = J0 R,   D_k+1 = D_k + alpha J0 E_k               (Eqs. 2-8, alpha real)
//   adaptive:     learning run  Dh_k = D_k + alpha J_k E_k                 (Eq. 66)
//                 dC_k = Ch_k - C_k,  alpha_k = alpha (dC^H E_k)/(dC^H dC)  (Eq. 68)
//                 control run   D_k+1 = D_k + s_k,  s_k = alpha_k J_k E_k  (Eq. 60)
//                 y_k = C_k+1 - C_k
//                 J_k+1 = J_k + (s_k - J_k y_k)(s_k^H J_k)/(s_k^H J_k y_k)  (Eq. 61)
//   secant:       every run a control run; the model error G = H J0 fitted over bands of lines
//                 to the secant pairs of consecutive runs, D_k+1 = J0 (U_k + g G^-1 E_k)
//                 (secant_kernels.hpp)
//   freeze:       ||E(f)|| / ||R(f)|| < tolerance holds that line's D, J and alpha_k.
//
// The step is taken as s_k = (alpha_k / alpha) * (Dh_k - D_k) using the learning drive that was
// really played; without limit scaling that is exactly alpha_k J_k E_k, and with scaling it
// stays the least-squares multiple of a step whose response was measured.
//
// Safeguards (ours, ALGORITHM.md): a line is iterated only where J0 is non-zero and
// ||R|| > noise_floor_factor ||N||; where ||dC|| <= factor sqrt(2) ||N|| (the difference of two
// noisy runs) alpha_k falls back to alpha; |alpha_k| <= max_alpha (same phase); Broyden is
// skipped where |s^H J y| < broyden_min_cos ||s|| ||J y||, or ||y|| <= factor sqrt(2) ||N||.
//
// The core never sees a time signal: the caller plays `planned_drive()` (possibly scaled down
// as a whole by a limit check) and hands back the measured response spectrum.
#pragma once

#include <Eigen/Core>

#include "config/rig_config.hpp"
#include "control/iterate/iteration_state.hpp"
#include "control/signal/spectra.hpp"

namespace shake::control::iterate {

/// Largest channel count the per-line kernels handle without heap temporaries: every channel a
/// rig may have.
inline constexpr Eigen::Index kMaxChannels = config::kMaxRigChannels;

/// Per-line norms that the thresholds use; fixed for a campaign.
struct LineScales {
  Eigen::VectorXd reference_norm;  ///< ||R(f)||
  Eigen::VectorXd noise_norm;      ///< ||N(f)||, zero without a noise floor
};

class SpectralIteration {
 public:
  /// reference R and noise_floor: channels x lines; j0: channels x channels per line (zero
  /// outside the control band). An empty noise_floor means a noise-free measurement.
  /// line_spacing_hz (fs / samples) sizes the secant method's bands of lines (0: the smallest
  /// band, 2 n lines). Throws std::invalid_argument on mismatched shapes or settings out of range.
  SpectralIteration(const Spectra& reference, const LineMatrices& j0,
                    const config::IterationConfig& settings, const Spectra& noise_floor = {},
                    double line_spacing_hz = 0.0);
  /// Resumes a saved campaign with (possibly changed) gains and tolerances.
  SpectralIteration(IterationState state, const config::IterationConfig& settings);

  [[nodiscard]] RunKind next_kind() const { return state_.next_kind; }
  [[nodiscard]] int iteration() const { return state_.iteration; }
  /// The drive (channels x lines) to play next.
  [[nodiscard]] const Spectra& planned_drive() const { return state_.planned; }

  /// The measured response of the run just played, whose drive was drive_scale * planned_drive()
  /// (drive_scale in (0, 1] when a limit check scaled it down). Throws std::invalid_argument on
  /// a wrong shape, a non-finite value or a bad scale, and then changes nothing.
  void record_response(const Spectra& response, double drive_scale = 1.0);

  [[nodiscard]] const IterationState& state() const { return state_; }
  [[nodiscard]] const Spectra& reference() const { return state_.reference; }
  [[nodiscard]] const Spectra& drive() const { return state_.drive; }
  [[nodiscard]] const Spectra& response() const { return state_.response; }
  [[nodiscard]] const LineMatrices& impedance() const { return state_.impedance; }
  [[nodiscard]] const Eigen::VectorXcd& alpha() const { return state_.alpha; }
  [[nodiscard]] const LineFlags& active() const { return state_.active; }
  [[nodiscard]] const LineFlags& frozen() const { return state_.frozen; }
  [[nodiscard]] int table_runs() const { return state_.table_runs(); }
  [[nodiscard]] const config::IterationConfig& settings() const { return settings_; }
  /// E = R - C of the last control run (R before the first run).
  [[nodiscard]] Spectra error() const;

  /// Level-up (campaign --levels): this iterator, fresh for the next level's reference, takes
  /// over what `lower` learnt at the level below, the next level being `ratio` times louder.
  /// The first drive here is ratio times the drive `lower` would play next (its last control
  /// drive for the adaptive method, whose next run is a learning run), on every line that
  /// `lower` iterated; the model is carried as it is: the secant bands' sums (the pairs keep
  /// their measured amplitudes, so their weight against the ridge stays what their noise
  /// earned) or the adaptive impedance J_k. Nothing of the lower level's responses is kept:
  /// the rig is nonlinear, so the first run here pairs with nothing, and its step is taken with
  /// the carried model (the secant's first gain is then 1, not secant_first_gain). Throws
  /// std::invalid_argument if the two differ in method, shape or band layout, or ratio <= 0.
  void carry_from(const SpectralIteration& lower, double ratio);

 private:
  void record_control(const Spectra& response, double scale);
  void record_learning(const Spectra& response, double scale);

  config::IterationConfig settings_;
  IterationState state_;
  LineScales scales_;
};

/// Throws std::invalid_argument naming the setting that is out of range.
void validate_settings(const config::IterationConfig& settings);

}  // namespace shake::control::iterate
