#include "config/account_check.hpp"

#include <grp.h>
#include <pwd.h>
#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace shake::config {
namespace {

bool group_exists(const std::string& name) {
  std::vector<char> buffer(16384);
  group gr{};
  group* found = nullptr;
  return getgrnam_r(name.c_str(), &gr, buffer.data(), buffer.size(), &found) == 0 && found;
}

bool user_exists(const std::string& name) {
  std::vector<char> buffer(16384);
  passwd pw{};
  passwd* found = nullptr;
  return getpwnam_r(name.c_str(), &pw, buffer.data(), buffer.size(), &found) == 0 && found;
}

/// Where `daemon.<key>` (or its `index`-th element) is in the file; 0 when not found (the
/// file changed since, or the value came from a default).
std::pair<int, int> where(const YAML::Node& daemon, const char* key, int index) {
  if (!daemon || !daemon.IsMap() || !daemon[key]) return {0, 0};
  YAML::Node node = daemon[key];
  if (index >= 0) {
    if (!node.IsSequence() || static_cast<std::size_t>(index) >= node.size()) return {0, 0};
    node = node[static_cast<std::size_t>(index)];
  }
  return {node.Mark().line + 1, node.Mark().column + 1};
}

}  // namespace

std::vector<Diagnostic> check_accounts(const RigConfig& rig) {
  YAML::Node daemon;
  try {
    daemon = YAML::LoadFile(rig.source_file)["daemon"];
  } catch (const YAML::Exception&) {
    // Not a file (parsed from text): the key alone names the place.
  }
  std::vector<Diagnostic> errors;
  const auto refuse = [&](const char* key, int index, const std::string& message) {
    const auto [line, column] = where(daemon, key, index);
    std::string path = std::string("daemon.") + key;
    if (index >= 0) path += "[" + std::to_string(index) + "]";
    errors.push_back({rig.source_file, line, column, path, message});
  };
  const DaemonConfig& d = rig.daemon;
  if (!d.socket_group.empty() && !group_exists(d.socket_group)) {
    refuse("socket_group", -1,
           "no group named '" + d.socket_group +
               "' on this machine (create it with groupadd, "
               "or leave socket_group out for a socket only its owner may use)");
  }
  for (std::size_t i = 0; i < d.motion_groups.size(); ++i) {
    if (!group_exists(d.motion_groups[i])) {
      refuse("motion_groups", static_cast<int>(i),
             "no group named '" + d.motion_groups[i] + "' on this machine");
    }
  }
  for (std::size_t i = 0; i < d.motion_users.size(); ++i) {
    if (!user_exists(d.motion_users[i])) {
      refuse("motion_users", static_cast<int>(i),
             "no user named '" + d.motion_users[i] + "' on this machine");
    }
  }
  return errors;
}

}  // namespace shake::config
