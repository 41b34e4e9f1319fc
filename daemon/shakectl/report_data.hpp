// What `shakectl report` plots, computed from a campaign folder with the project's own signal
// code: RMSE per iteration (summary.json), the last iteration's reference, response and error,
// their error spectra (Welch), 5 %-damped response spectra (Nigam-Jennings), the FRF used
// with its coherence, alpha_k and the impedance diagonal at the probe line.
//
// Every file is checked before anything is computed: a missing or corrupt one is an
// InputError naming it (and the key or line).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace shake::daemon::shakectl {

/// The report's data for the campaign folder `dir` (throws config::InputError).
nlohmann::json campaign_report_data(const std::string& dir);

}  // namespace shake::daemon::shakectl
