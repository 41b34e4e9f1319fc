// Who gets a connection to the operator socket when many want one. `stop` and `abort` must
// always get through (any user who can reach the socket may send them), so no one user, nor
// a few, can hold every connection:
//   - one user (uid) holds at most `max_per_user` connections; the next is refused;
//   - at `max_connections`, a newcomer who holds fewer than the largest holder less one takes
//     the place of one of that holder's connections (the least recently used, idle first),
//     which is told why and closed; otherwise the newcomer is refused;
//   - a connection that sends no line within `first_line_timeout` is closed (socket_server).
// So a user holding 128 idle connections (the trial's lock-out) is impossible, and a handful of
// users holding all of them still lose one to each operator who has fewer.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <map>
#include <string>

namespace shake::daemon {

struct AdmissionLimits {
  std::size_t max_connections = 128;
  std::size_t max_per_user = 16;
};

struct Admission {
  enum class Kind { Admit, Refuse, EvictThenAdmit };
  Kind kind = Kind::Admit;
  uid_t evict_from = 0;  ///< EvictThenAdmit: the user one of whose connections makes room
  std::string reason;    ///< Refuse: what the newcomer is told
};

/// `open`: connections held per uid now.
Admission admit(const std::map<uid_t, std::size_t>& open, uid_t newcomer,
                const AdmissionLimits& limits);

}  // namespace shake::daemon
