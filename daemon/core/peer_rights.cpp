#include "daemon/core/peer_rights.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "daemon/rt/capabilities.hpp"

namespace shake::daemon {
namespace {

// setfsuid / setfsgid return the previous id and cannot report an error; asking with an
// invalid id (-1) changes nothing and returns the current one.
uid_t current_fsuid() {
  return static_cast<uid_t>(syscall(SYS_setfsuid, -1));
}
gid_t current_fsgid() {
  return static_cast<gid_t>(syscall(SYS_setfsgid, -1));
}

std::vector<gid_t> current_groups() {
  const int n = getgroups(0, nullptr);
  std::vector<gid_t> groups(static_cast<std::size_t>(n > 0 ? n : 0));
  if (n > 0 && getgroups(n, groups.data()) < 0) groups.clear();
  return groups;
}

/// This thread only (the raw syscall; glibc's setgroups() applies to every thread).
bool set_thread_groups(const std::vector<gid_t>& groups) {
  return syscall(SYS_setgroups, groups.size(), groups.data()) == 0;
}

void set_identity(uid_t uid, gid_t gid, const std::vector<gid_t>& groups) {
  // Groups and gid first: changing them needs CAP_SETGID, which a nonzero fsuid keeps but
  // the order makes plain. The fsuid last: from then on the fs capabilities are gone.
  if (!set_thread_groups(groups)) {
    throw std::runtime_error(std::string("cannot take the peer's groups: ") + std::strerror(errno));
  }
  syscall(SYS_setfsgid, gid);
  syscall(SYS_setfsuid, uid);
  if (current_fsuid() != uid || current_fsgid() != gid) {
    throw std::runtime_error("cannot take the peer's file identity (uid " + std::to_string(uid) +
                             ", gid " + std::to_string(gid) + ")");
  }
}

/// Root, or a daemon given CAP_SETUID and CAP_SETGID (the unit's AmbientCapabilities=): it
/// may take any identity for its file system access.
bool can_take_identities() {
  return geteuid() == 0 || (rt::has_capability(CAP_SETUID) && rt::has_capability(CAP_SETGID));
}

}  // namespace

FileIdentity PeerRights::daemon() {
  FileIdentity d;
  d.uid = geteuid();
  d.gid = getegid();
  d.groups = current_groups();
  d.user = "the daemon";
  return d;
}

std::optional<std::string> cannot_act_as(const FileIdentity& who) {
  const uid_t self = geteuid();
  if (can_take_identities() || who.uid == self || who.uid == 0) return std::nullopt;
  return "the daemon runs as uid " + std::to_string(self) +
         " without CAP_SETUID and CAP_SETGID, so it cannot open files with the rights of " +
         who.user + " (uid " + std::to_string(who.uid) +
         "); run it as shaketabled.service does (AmbientCapabilities=CAP_SETUID CAP_SETGID), "
         "as root, or as that user";
}

PeerRights::PeerRights(const FileIdentity& who) {
  if (auto why = cannot_act_as(who)) throw std::runtime_error(*why);
  // Without the capabilities we act only for ourselves or for root: our own rights are right
  // (for root, fewer than its own).
  if (!can_take_identities()) return;
  old_fsuid_ = current_fsuid();
  old_fsgid_ = current_fsgid();
  old_groups_ = current_groups();
  switched_ = true;
  try {
    set_identity(who.uid, who.gid, who.groups);
  } catch (...) {
    set_identity(old_fsuid_, old_fsgid_, old_groups_);
    throw;
  }
}

PeerRights::~PeerRights() {
  if (!switched_) return;
  // The fsuid back first (for a root daemon, fsuid 0 restores the capabilities that setting
  // the groups needs; CAP_SETGID is no file system capability and stays either way).
  syscall(SYS_setfsuid, old_fsuid_);
  syscall(SYS_setfsgid, old_fsgid_);
  set_thread_groups(old_groups_);
}

}  // namespace shake::daemon
