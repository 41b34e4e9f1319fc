// spdlog set-up: to stderr, with syslog level prefixes ("<3>...") and no timestamps when
// stderr is the journal (systemd sets JOURNAL_STREAM), timestamps otherwise.
#pragma once

#include <string>

namespace shake::daemon {

/// Installs the default logger at `level` (trace|debug|info|warn|error).
void setup_logging(const std::string& level);

}  // namespace shake::daemon
