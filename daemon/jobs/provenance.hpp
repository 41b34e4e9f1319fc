// Where a campaign's record came from, written into summary.json as `provenance` so that a
// campaign folder stands on its own in an archive: the software and its git revision, when
// (ISO 8601, UTC), on which host, started by whom, on which rig, and the configuration file
// the daemon ran with (its path, SHA-256 as `sha256sum` prints it, and a copy in the folder as
// `config.yaml`).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "config/rig_config.hpp"

namespace shake::daemon {

/// The configuration's copy in a campaign folder.
inline constexpr const char* kConfigCopy = "config.yaml";

/// The software's version and the git revision it was configured from ("unknown" outside git).
std::string software_version();
std::string git_revision();

/// `provenance` as a run file's root attributes: each leaf as text under its dotted path
/// (`provenance.software.git_revision`), and the whole object as JSON (`provenance`), so that
/// h5py's attrs and MATLAB's h5readatt read each one alone. Null: none.
std::vector<std::pair<std::string, std::string>> provenance_attributes(
    const nlohmann::json& provenance);

/// `provenance` for a campaign started now by `user` on `rig` (its config text as loaded).
nlohmann::json provenance_now(const config::RigConfig& rig, const std::string& user);

}  // namespace shake::daemon
