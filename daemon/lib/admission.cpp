#include "daemon/lib/admission.hpp"

namespace shake::daemon {

Admission admit(const std::map<uid_t, std::size_t>& open, uid_t newcomer,
                const AdmissionLimits& limits) {
  std::size_t total = 0;
  uid_t largest = newcomer;
  std::size_t largest_count = 0;
  for (const auto& [uid, n] : open) {
    total += n;
    if (n > largest_count) {
      largest = uid;
      largest_count = n;
    }
  }
  const auto held = open.find(newcomer);
  const std::size_t mine = held == open.end() ? 0 : held->second;
  Admission a;
  if (mine >= limits.max_per_user) {
    a.kind = Admission::Kind::Refuse;
    a.reason = "this user holds " + std::to_string(mine) + " connections, the most one user may (" +
               std::to_string(limits.max_per_user) + "); close one and retry";
    return a;
  }
  if (total < limits.max_connections) return a;
  // Full. Fewer than the largest holder less one: take one of theirs (less one: two users at
  // nearly the same count would otherwise take each other's connections in turn).
  if (largest_count > mine + 1) {
    a.kind = Admission::Kind::EvictThenAdmit;
    a.evict_from = largest;
    return a;
  }
  a.kind = Admission::Kind::Refuse;
  a.reason = "the daemon serves at most " + std::to_string(limits.max_connections) +
             " connections at once, and no user holds more than this one; close one and retry";
  return a;
}

}  // namespace shake::daemon
