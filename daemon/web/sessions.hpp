// Browser sessions: who a request comes from. A browser gets a viewer session on its first
// visit (a cookie and a CSRF token); the token the console printed at start, or the configured
// password, makes it an operator. Bounded: the least recently used session is forgotten first.
#pragma once

#include <chrono>
#include <cstddef>
#include <list>
#include <optional>
#include <string>
#include <unordered_map>

namespace shake::web {

enum class Role { Viewer, Operator };
const char* role_name(Role r);

struct Session {
  std::string id;    ///< the cookie's value (128 random bits, hex)
  std::string csrf;  ///< sent back in X-CSRF-Token on every state-changing request
  Role role = Role::Viewer;
  std::string short_id() const { return id.substr(0, 8); }  ///< for the log
};

/// `bytes` random bytes from getrandom(2), as hex.
std::string random_hex(std::size_t bytes);
/// Compares in time independent of where the strings differ.
bool constant_time_equal(const std::string& a, const std::string& b);
/// True when `password` matches the crypt(3) `hash` (yescrypt, sha512-crypt, ...).
bool password_matches(const std::string& password, const std::string& hash);

class Sessions {
 public:
  static constexpr std::size_t kMaxSessions = 256;
  explicit Sessions(std::string login_token) : token_(std::move(login_token)) {}

  [[nodiscard]] const std::string& login_token() const { return token_; }
  /// A new viewer session.
  Session& create();
  /// The session of cookie value `id` (and marks it recently used), or nullptr.
  Session* find(const std::string& id);
  /// A fresh operator session (never the one the browser came with) when `token` is the
  /// console's; nullptr otherwise.
  Session* login_with_token(const std::string& token);
  /// A fresh operator session, for a password the caller checked.
  Session& create_operator();
  [[nodiscard]] std::size_t size() const { return by_id_.size(); }

 private:
  std::string token_;
  std::list<Session> order_;  ///< most recently used first
  std::unordered_map<std::string, std::list<Session>::iterator> by_id_;
};

}  // namespace shake::web
