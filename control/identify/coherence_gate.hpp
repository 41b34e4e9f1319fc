// Quality gate of an identified FRF: multiple coherence in the control band.
//
// Where the coherence of an output is below the threshold, noise or nonlinearity dominate the
// estimate there, and an impedance built on it would steer the iteration wrongly. The gate
// reports, per output, the in-band fraction below the threshold and the worst line; with
// `refuse` set it fails the FRF, otherwise it only warns.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "control/identify/frf.hpp"

namespace shake::control {

struct CoherenceGateSpec {
  double threshold = 0.8;
  std::array<double, 2> band_hz{0.1, 20.0};
  bool refuse = false;
};

struct CoherenceGateResult {
  bool passed = true;                         ///< false only when refusing and some line failed
  /// One line per output that has low-coherence lines, `output Z1: multiple coherence below
  /// ...`: without a severity word, which each reader adds once (a warning printed as
  /// "coherence warning: warning: ..." before).
  std::vector<std::string> findings;
  [[nodiscard]] std::string message() const;  ///< all findings, one per line
};

CoherenceGateResult check_coherence(const Frf& frf, const CoherenceGateSpec& spec);

}  // namespace shake::control
