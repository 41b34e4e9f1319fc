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

namespace {

void flatten(const nlohmann::json& j, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) flatten(value, path + "." + key, out);
  } else if (j.is_string()) {
    out.emplace_back(path, j.get<std::string>());
  } else {
    out.emplace_back(path, j.dump());  // numbers, booleans and lists as JSON text
  }
}

}  // namespace

std::vector<std::pair<std::string, std::string>> provenance_attributes(
    const nlohmann::json& provenance) {
  std::vector<std::pair<std::string, std::string>> out;
  if (provenance.is_null()) return out;
  out.emplace_back("provenance", provenance.dump());
  flatten(provenance, "provenance", out);
  return out;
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
