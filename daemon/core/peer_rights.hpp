// Files that a request names are opened with the requesting peer's rights, never the daemon's.
//
// `load-frf /etc/shadow` must fail as the peer's own open would, and `campaign --out` must
// create the folder as the peer (owned by it, where it may write). On Linux the filesystem identity
// is per thread: PeerRights sets the calling thread's fsuid, fsgid and supplementary groups to the
// peer's (raw syscalls: glibc's wrappers of setgroups would change every thread of the process) and
// restores them when it goes. While the fsuid is not 0 the kernel drops the thread's filesystem
// capabilities (CAP_DAC_OVERRIDE and the like), so permission checks are exactly the peer's.
//
// The unit runs the daemon as the unprivileged user shaketable with CAP_SETUID and CAP_SETGID,
// which is what setfsuid, setfsgid and setgroups need; its file system capabilities are none,
// so a peer's rights are then exactly the peer's (root's without CAP_DAC_OVERRIDE: fewer).
// Without those capabilities the daemon cannot take another user's identity: it may then act
// only for a peer of its own uid, or for root (whose rights include the daemon's); any other
// peer is refused with a message that says why.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace shake::daemon {

/// Who a file operation is done for: uid, primary gid and supplementary gids.
struct FileIdentity {
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;
  std::string user;  ///< for messages
};

/// Why the daemon cannot act with `who`'s rights, or nothing.
std::optional<std::string> cannot_act_as(const FileIdentity& who);

/// RAII: the calling thread's filesystem identity is `who` until destruction (nested scopes
/// restore what was there before). Throws std::runtime_error when it cannot act as `who`.
class PeerRights {
 public:
  explicit PeerRights(const FileIdentity& who);
  ~PeerRights();
  PeerRights(const PeerRights&) = delete;
  PeerRights& operator=(const PeerRights&) = delete;

  /// The daemon's own identity (for its own files inside a peer's job, e.g. data_dir).
  static FileIdentity daemon();

 private:
  bool switched_ = false;
  uid_t old_fsuid_ = 0;
  gid_t old_fsgid_ = 0;
  std::vector<gid_t> old_groups_;
};

}  // namespace shake::daemon
