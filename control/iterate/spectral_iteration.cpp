#include "control/iterate/spectral_iteration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "control/iterate/line_kernels.hpp"
#include "control/iterate/secant_kernels.hpp"

namespace shake::control::iterate {

namespace {

using Eigen::Index;

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("spectral iteration: " + message);
}

std::string shape(Index rows, Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

LineScales line_scales(const IterationState& st) {
  LineScales scales;
  scales.reference_norm = st.reference.colwise().norm().transpose();
  if (st.noise_floor.size() == 0) {
    scales.noise_norm = Eigen::VectorXd::Zero(st.lines());
  } else {
    scales.noise_norm = st.noise_floor.colwise().norm().transpose();
  }
  return scales;
}

detail::StepSettings step_settings(const config::IterationConfig& s, double scale, double gain,
                                   bool broyden) {
  detail::StepSettings set;
  set.scale = scale;
  set.gain = gain;
  set.tolerance = s.tolerance;
  set.max_alpha = s.max_alpha;
  set.min_cos = s.broyden_min_cos;
  set.noise_factor = s.noise_floor_factor;
  set.broyden = broyden;
  return set;
}

}  // namespace

void validate_settings(const config::IterationConfig& s) {
  require(s.gain > 0.0 && s.gain <= 2.0, "iteration.gain must lie in (0, 2]");
  require(s.learning_gain > 0.0 && s.learning_gain <= 1.0,
          "iteration.learning_gain must lie in (0, 1]");
  require(s.tolerance >= 0.0 && s.tolerance < 1.0, "iteration.tolerance must lie in [0, 1)");
  require(s.max_alpha > 0.0, "iteration.max_alpha must be positive");
  require(s.broyden_min_cos >= 0.0 && s.broyden_min_cos < 1.0,
          "iteration.broyden_min_cos must lie in [0, 1)");
  require(s.noise_floor_factor >= 0.0, "iteration.noise_floor_factor must not be negative");
  require(s.secant_band_hz > 0.0, "iteration.secant_band_hz must be positive");
  require(s.secant_first_gain > 0.0 && s.secant_first_gain <= 1.0,
          "iteration.secant_first_gain must lie in (0, 1]");
}

SpectralIteration::SpectralIteration(const Spectra& reference, const LineMatrices& j0,
                                     const config::IterationConfig& settings,
                                     const Spectra& noise_floor, double line_spacing_hz)
    : settings_(settings) {
  validate_settings(settings);
  const Index n = reference.rows();
  const Index lines = reference.cols();
  require(n >= 1 && n <= kMaxChannels,
          "channel count " + std::to_string(n) + " outside 1.." + std::to_string(kMaxChannels));
  require(lines >= 1, "the reference has no lines");
  require(j0.rows() == n && j0.cols() == n && j0.lines() == lines,
          "impedance is " + shape(j0.rows(), j0.cols()) + " x " + std::to_string(j0.lines()) +
              " lines, expected " + shape(n, n) + " x " + std::to_string(lines));
  require(noise_floor.size() == 0 || (noise_floor.rows() == n && noise_floor.cols() == lines),
          "noise floor is " + shape(noise_floor.rows(), noise_floor.cols()) + ", expected " +
              shape(n, lines));
  require(reference.allFinite() && j0.data().allFinite() && noise_floor.allFinite(),
          "reference, impedance and noise floor must be finite");

  IterationState& st = state_;
  st.method = settings.method;
  st.reference = reference;
  st.noise_floor = noise_floor;
  st.impedance = j0;
  st.planned.resize(n, lines);
  for (Index l = 0; l < lines; ++l) st.planned.col(l).noalias() = j0[l] * reference.col(l);
  st.drive = st.planned;
  st.response = Spectra::Zero(n, lines);
  st.alpha = Eigen::VectorXcd::Zero(lines);
  st.frozen = LineFlags::Zero(lines);
  st.gain_source.setConstant(lines, GainSource::None);
  st.broyden.setConstant(lines, BroydenOutcome::None);
  st.active.resize(lines);
  scales_ = line_scales(st);
  for (Index l = 0; l < lines; ++l) {
    const bool in_band = j0[l].cwiseAbs().maxCoeff() > 0.0;
    const double r = scales_.reference_norm[l];
    const bool above_noise = r > 0.0 && r > settings.noise_floor_factor * scales_.noise_norm[l];
    // The secant method also iterates lines where the reference is quiet: the rig's own
    // repeatable response there (harmonics of the vertical motion at the band's top,
    // docs/iteration.md, "The vertical floor, diagnosed") is an error it can remove, and its
    // Wiener weight keeps it from driving a line at the noise floor by its noise.
    const bool secant = settings.method == config::IterationMethod::Secant;
    st.active[l] = (in_band && (above_noise || secant)) ? 1 : 0;
  }
  if (settings.method == config::IterationMethod::Secant) {
    const Index min_lines = 2 * n;
    const double wanted =
        line_spacing_hz > 0.0 ? std::round(settings.secant_band_hz / line_spacing_hz) : 0.0;
    st.band_lines = static_cast<std::int32_t>(
        std::clamp<Index>(static_cast<Index>(wanted), min_lines, std::max(min_lines, lines)));
    const Index bands = detail::secant_bands(lines, st.band_lines);
    st.model_input = reference;
    st.model_planned = reference;
    st.band_uu = LineMatrices(n, n, bands);
    st.band_yu = LineMatrices(n, n, bands);
    st.line_fit = neutral_line_fit(lines);
  }
}

SpectralIteration::SpectralIteration(IterationState state, const config::IterationConfig& settings)
    : settings_(settings), state_(std::move(state)) {
  validate_settings(settings);
  const IterationState& st = state_;
  const Index n = st.channels();
  const Index lines = st.lines();
  require(settings.method == st.method, "the saved campaign used the other iteration method");
  require(n >= 1 && n <= kMaxChannels && lines >= 1, "saved state has no channels or lines");
  const auto spectra_ok = [&](const Spectra& x) { return x.rows() == n && x.cols() == lines; };
  require(spectra_ok(st.drive) && spectra_ok(st.response) && spectra_ok(st.planned) &&
              (st.noise_floor.size() == 0 || spectra_ok(st.noise_floor)),
          "saved spectra do not match the reference's " + shape(n, lines));
  require(st.impedance.rows() == n && st.impedance.cols() == n && st.impedance.lines() == lines,
          "saved impedance does not match the reference");
  require(st.alpha.size() == lines && st.active.size() == lines && st.frozen.size() == lines &&
              st.gain_source.size() == lines && st.broyden.size() == lines,
          "saved per-line arrays do not match the reference");
  require(st.iteration >= 0 && st.learning_runs >= 0 && st.control_runs >= 0,
          "saved run counters are negative");
  if (st.method == config::IterationMethod::Secant) {
    require(st.band_lines >= 1 && spectra_ok(st.model_input) && spectra_ok(st.model_planned),
            "saved secant state does not match the reference");
    const Index bands = detail::secant_bands(lines, st.band_lines);
    const auto band_ok = [&](const LineMatrices& m) {
      return m.rows() == n && m.cols() == n && m.lines() == bands;
    };
    require(band_ok(st.band_uu) && band_ok(st.band_yu),
            "saved secant bands do not match the reference");
    require(st.line_fit.rows() == kLineFitRows && st.line_fit.cols() == lines,
            "saved secant line fits do not match the reference");
  }
  scales_ = line_scales(st);
}

void SpectralIteration::carry_from(const SpectralIteration& lower, double ratio) {
  const IterationState& from = lower.state_;
  IterationState& st = state_;
  require(std::isfinite(ratio) && ratio > 0.0, "level ratio must be positive");
  require(from.method == st.method, "the lower level used another method");
  require(from.channels() == st.channels() && from.lines() == st.lines() &&
              from.band_lines == st.band_lines,
          "the lower level's lines do not match this level's");
  require(st.table_runs() == 0, "carry_from needs a fresh iterator");
  const bool adaptive = st.method == config::IterationMethod::Adaptive;
  const Spectra& next = adaptive && from.next_kind == RunKind::Learning ? from.drive : from.planned;
  for (Index l = 0; l < st.lines(); ++l) {
    if (from.active[l] == 0) continue;  // this level's own D0 there (J0 R)
    st.planned.col(l) = ratio * next.col(l);
    st.drive.col(l) = st.planned.col(l);
    if (st.method == config::IterationMethod::Secant) {
      st.model_planned.col(l) = ratio * from.model_planned.col(l);
      st.model_input.col(l) = st.model_planned.col(l);
    }
  }
  if (st.method == config::IterationMethod::Secant) {
    st.band_uu = from.band_uu;
    st.band_yu = from.band_yu;
    st.line_fit = from.line_fit;
    st.carried_model = 1;
  }
  if (adaptive) st.impedance = from.impedance;
}

Spectra SpectralIteration::error() const {
  if (!state_.has_response) return state_.reference;
  return state_.reference - state_.response;
}

void SpectralIteration::record_response(const Spectra& response, double drive_scale) {
  const IterationState& st = state_;
  require(response.rows() == st.channels() && response.cols() == st.lines(),
          "response is " + shape(response.rows(), response.cols()) + ", expected " +
              shape(st.channels(), st.lines()));
  require(response.allFinite(), "the response contains NaN or infinite values");
  require(std::isfinite(drive_scale) && drive_scale > 0.0 && drive_scale <= 1.0,
          "drive scale " + std::to_string(drive_scale) + " outside (0, 1]");
  if (st.next_kind == RunKind::Learning) {
    record_learning(response, drive_scale);
  } else {
    record_control(response, drive_scale);
  }
}

void SpectralIteration::record_control(const Spectra& response, double scale) {
  IterationState& st = state_;
  if (st.method == config::IterationMethod::Secant) {
    const detail::SecantSettings set{.scale = scale,
                                     .first_gain = settings_.secant_first_gain,
                                     .tolerance = settings_.tolerance};
    detail::dispatch_channels(st.channels(), [&](auto tag) {
      detail::after_secant_control_run<decltype(tag)::value>(st, response, scales_, set);
    });
    st.has_response = true;
    ++st.control_runs;
    ++st.iteration;
    return;
  }
  const bool adaptive = st.method == config::IterationMethod::Adaptive;
  const double gain = adaptive ? settings_.learning_gain : settings_.gain;
  const detail::StepSettings set = step_settings(settings_, scale, gain, adaptive);
  detail::dispatch_channels(st.channels(), [&](auto tag) {
    detail::after_control_run<decltype(tag)::value>(st, response, scales_, set);
  });
  if (!adaptive) {
    for (Index l = 0; l < st.lines(); ++l) {
      const bool live = st.active[l] != 0 && st.frozen[l] == 0;
      st.alpha[l] = live ? cplx(settings_.gain) : st.alpha[l];
      st.gain_source[l] = live ? GainSource::Nominal : GainSource::None;
    }
  }
  st.has_response = true;
  ++st.control_runs;
  if (adaptive) {
    st.next_kind = RunKind::Learning;
  } else {
    ++st.iteration;
  }
}

void SpectralIteration::record_learning(const Spectra& response, double scale) {
  IterationState& st = state_;
  const detail::StepSettings set = step_settings(settings_, scale, settings_.learning_gain, true);
  detail::dispatch_channels(st.channels(), [&](auto tag) {
    detail::after_learning_run<decltype(tag)::value>(st, response, scales_, set);
  });
  ++st.learning_runs;
  ++st.iteration;
  st.next_kind = RunKind::Control;
}

}  // namespace shake::control::iterate
