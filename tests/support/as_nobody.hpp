// Tests that act as another user (the daemon's peer-rights and connection-share rules): the
// user nobody, reachable only from root. A test asks for it first and skips without it (no
// root, or no such user), since nothing else can stand in for another uid.
#pragma once

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <optional>
#include <string>

namespace shake::test {

inline constexpr const char* kNeedsNobody =
    "needs root (to act as user nobody) and a user nobody";

struct OtherUser {
  uid_t uid = 0;
  gid_t gid = 0;
  std::string group;  ///< the name of its primary group (for daemon.socket_group)
};

/// The user nobody, when this process may become it (root), else nothing.
inline std::optional<OtherUser> nobody_if_root() {
  const passwd* pw = getpwnam("nobody");
  if (pw == nullptr || getuid() != 0) return std::nullopt;
  const group* g = getgrgid(pw->pw_gid);
  return OtherUser{pw->pw_uid, pw->pw_gid, g != nullptr ? g->gr_name : ""};
}

/// In a forked child: drop every group and become `u`. false when the kernel refused.
inline bool become(const OtherUser& u) {
  return setgroups(0, nullptr) == 0 && setgid(u.gid) == 0 && setuid(u.uid) == 0;
}

}  // namespace shake::test
