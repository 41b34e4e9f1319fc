// An errno value as text for log lines and error messages: "Operation not permitted (errno 1)".
#pragma once

#include <cstring>
#include <string>

namespace shake::daemon::rt {

inline std::string errno_text(int err) {
  return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")";
}

}  // namespace shake::daemon::rt
