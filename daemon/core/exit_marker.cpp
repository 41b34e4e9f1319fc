#include "daemon/core/exit_marker.hpp"

#include "control/io/atomic_write.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace shake::daemon {
namespace {

std::string marker_path(const std::string& data_dir) {
  return (std::filesystem::path(data_dir) / kExitMarkerFile).string();
}

/// The marker's first line, or empty.
std::string marker_text(const std::string& data_dir) {
  std::ifstream in(marker_path(data_dir));
  std::string line;
  std::getline(in, line);
  return line;
}

bool is_running(const std::string& text) {
  return text.rfind("running", 0) == 0;
}

}  // namespace

std::string read_previous_exit(const std::string& data_dir) {
  const std::string text = marker_text(data_dir);
  if (text == "clean" || text == "watchdog" || text == "crash" || text.rfind("signal ", 0) == 0) {
    return text;
  }
  return "unknown";
}

bool write_exit_marker(const std::string& data_dir, const std::string& what) {
  try {
    control::write_file_atomically(marker_path(data_dir), what + "\n");
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

std::string exit_from_systemd(const char* service_result, const char* exit_code,
                              const char* exit_status) {
  const std::string result = service_result != nullptr ? service_result : "";
  const std::string code = exit_code != nullptr ? exit_code : "";
  const std::string status = exit_status != nullptr ? exit_status : "";
  if (result == "watchdog") return "watchdog";
  if (code == "dumped") return "crash";
  if (code == "killed") return "signal " + (status.empty() ? std::string("?") : status);
  if (code == "exited" && !status.empty() && status != "0") return "crash";
  return "";
}

std::string record_exit(const std::string& data_dir) {
  const std::string text = marker_text(data_dir);
  if (is_running(text)) {
    const std::string seen = exit_from_systemd(
        std::getenv("SERVICE_RESULT"), std::getenv("EXIT_CODE"), std::getenv("EXIT_STATUS"));
    if (!seen.empty()) write_exit_marker(data_dir, seen);
  }
  return read_previous_exit(data_dir);
}

}  // namespace shake::daemon
