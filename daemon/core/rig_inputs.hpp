// Files an operator hands the daemon, loaded and checked against the rig before anything
// changes: references and FRF files. A reference CSV with exactly the rig's channels at the
// rig's rate is taken as conditioned already (`shakectl reference build` writes such files);
// any other CSV (columns mapped by name, any rate) and an AT2 for one channel are conditioned
// as the offline `shakectl reference build` does. Every reference is checked against the
// stroke, velocity and acceleration limits. Errors throw std::runtime_error
// (config::InputError for a bad file) whose text names the file and, where known, the line.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/identify/frf.hpp"
#include "control/reference/reference.hpp"

namespace shake::daemon {

struct LoadedReference {
  control::Reference reference;  ///< conditioned, at the rig's fs, the rig's channels (g)
  std::string source;            ///< the file (and channel)
  bool conditioned_here = true;  ///< false: the file was a conditioned reference already
  bool fits = true;              ///< stroke, velocity, acceleration within the limits
  std::string fit_report;        ///< one line per channel
  /// What was done to it (summary.json's provenance.reference.conditioning), and what the
  /// conditioning warns of (control/reference/conditioning.hpp: energy it removed).
  nlohmann::json conditioning;
  std::vector<std::string> warnings;
};

/// A CSV maps its columns onto the rig's channels; an AT2 drives `channel` (others quiet).
LoadedReference load_rig_reference(const config::RigConfig& rig, const std::string& path,
                                   const std::optional<std::string>& channel);

/// An FRF CSV that fits the rig's channels and band.
control::Frf load_rig_frf(const config::RigConfig& rig, const std::string& path);

}  // namespace shake::daemon
