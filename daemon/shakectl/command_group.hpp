// shakectl is a dispatcher: `shakectl <group> <verb> [arguments]`. Each group (reference, frf,
// and the daemon's socket commands) lives in its own file and registers here.
#pragma once

#include <string>
#include <vector>

namespace shake::daemon::shakectl {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  ///< the command ran and said no (e.g. does not fit)
inline constexpr int kExitUsage = 2;    ///< bad arguments or bad input files

struct CommandGroup {
  const char* name;
  const char* summary;  ///< one line for `shakectl --help`
  const char* usage;    ///< the group's verbs and options
  /// Runs `<verb> [arguments]` (args[0] is the verb); returns the exit status.
  int (*run)(const std::vector<std::string>& args);
};

/// Offline commands on reference files (no daemon needed).
const CommandGroup& reference_group();
/// Offline commands on FRF files (no daemon needed).
const CommandGroup& frf_group();

}  // namespace shake::daemon::shakectl
