#include "control/identify/coherence_gate.hpp"

#include <cstdio>

namespace shake::control {

std::string CoherenceGateResult::message() const {
  std::string out;
  for (const auto& f : findings) out += f + '\n';
  return out;
}

CoherenceGateResult check_coherence(const Frf& frf, const CoherenceGateSpec& spec) {
  CoherenceGateResult result;
  for (Eigen::Index i = 0; i < frf.coherence.rows(); ++i) {
    int in_band = 0, below = 0;
    double worst = 2.0, worst_f = 0.0, first_f = -1.0, last_f = -1.0;
    for (Eigen::Index k = 0; k < frf.f_hz.size(); ++k) {
      const double f = frf.f_hz[k];
      if (f < spec.band_hz[0] || f > spec.band_hz[1]) continue;
      ++in_band;
      const double g2 = frf.coherence(i, k);
      if (g2 < worst) worst = g2, worst_f = f;
      if (g2 < spec.threshold) {
        ++below;
        if (first_f < 0.0) first_f = f;
        last_f = f;
      }
    }
    if (below == 0) continue;
    char text[320];
    std::snprintf(text, sizeof text,
                  "output %s: multiple coherence below %.3g on %d of %d lines in %.3g-%.3g Hz "
                  "(between %.3g and %.3g Hz; worst %.3f at %.3g Hz)",
                  frf.outputs[static_cast<std::size_t>(i)].c_str(), spec.threshold, below, in_band,
                  spec.band_hz[0], spec.band_hz[1], first_f, last_f, worst, worst_f);
    result.findings.emplace_back(text);
    if (spec.refuse) result.passed = false;
  }
  return result;
}

}  // namespace shake::control
