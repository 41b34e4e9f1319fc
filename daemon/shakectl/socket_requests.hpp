// Builds the JSON request of a socket command from shakectl's arguments (relative file paths
// are made absolute here: the daemon runs in another directory).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace shake::daemon::shakectl {

/// The request for `args` (args[0] is the command); throws UsageError.
nlohmann::json build_request(const std::vector<std::string>& args);

}  // namespace shake::daemon::shakectl
