// shakectl is a dispatcher: `shakectl <group> <verb> [arguments]`. Each group (reference, frf,
// and the daemon's socket commands) lives in its own file and registers here.
#pragma once

#include <string>
#include <vector>

namespace shake::daemon::shakectl {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;     ///< the command ran and said no (e.g. does not fit)
inline constexpr int kExitUsage = 2;       ///< bad arguments or bad input files
inline constexpr int kExitDetached = 130;  ///< Ctrl-C with --detach: the job goes on (128 + SIGINT)

struct CommandGroup {
  const char* name;
  const char* summary;  ///< one line for `shakectl --help`
  const char* usage;    ///< the group's verbs and options
  /// Runs `<verb> [arguments]` (args[0] is the verb); returns the exit status.
  int (*run)(const std::vector<std::string>& args);
  bool runs_without_verb = false;  ///< no verb: run({}) rather than the usage and status 2
  bool offline = true;             ///< needs no daemon (listed under "Offline")
};

struct Verb {
  const char* name;
  int (*run)(const std::vector<std::string>& args);  ///< arguments after the verb
};

/// Runs the verb args[0] of `group` among `verbs`; turns usage errors, bad input files and
/// any other failure into a message on stderr and kExitUsage.
int dispatch_verbs(const char* group, const char* usage, const std::vector<Verb>& verbs,
                   const std::vector<std::string>& args);

/// Offline commands on reference files (no daemon needed).
const CommandGroup& reference_group();
/// Offline commands on FRF files (no daemon needed).
const CommandGroup& frf_group();
/// Offline reading of campaign folders.
const CommandGroup& results_group();
/// A campaign folder as plots and an HTML page (offline).
const CommandGroup& report_group();
/// docs/configuration.md's reference tables (offline).
const CommandGroup& config_reference_group();
/// The commissioning checklist, walked on the rig and recorded.
const CommandGroup& commission_group();

}  // namespace shake::daemon::shakectl
