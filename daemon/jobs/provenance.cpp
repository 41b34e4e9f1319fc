#include "daemon/jobs/provenance.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>

#include "control/io/sha256.hpp"

#ifndef SHAKE_VERSION
#define SHAKE_VERSION "unknown"
#endif
#ifndef SHAKE_GIT_REVISION
#define SHAKE_GIT_REVISION "unknown"
#endif

namespace shake::daemon {

std::string software_version() {
  return SHAKE_VERSION;
}
std::string git_revision() {
  return SHAKE_GIT_REVISION;
}

nlohmann::json provenance_now(const config::RigConfig& rig, const std::string& user) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &utc);
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return {
      {"software",
       {{"name", "shaketable"}, {"version", software_version()}, {"git_revision", git_revision()}}},
      {"started_utc", when},
      {"host", host},
      {"user", user},
      {"rig", rig.name},
      {"config",
       {{"file", rig.source_file},
        {"sha256", control::sha256_hex(rig.source_text)},
        {"copy", kConfigCopy}}}};
}

}  // namespace shake::daemon
