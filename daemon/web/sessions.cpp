#include "daemon/web/sessions.hpp"

#include <crypt.h>
#include <sys/random.h>

#include <array>
#include <cerrno>
#include <memory>
#include <stdexcept>
#include <system_error>

namespace shake::web {

const char* role_name(Role r) {
  return r == Role::Operator ? "operator" : "viewer";
}

std::string random_hex(std::size_t bytes) {
  std::string raw(bytes, '\0');
  std::size_t got = 0;
  while (got < bytes) {
    const ssize_t n = getrandom(raw.data() + got, bytes - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::system_error(errno, std::generic_category(), "getrandom");
    }
    got += static_cast<std::size_t>(n);
  }
  static constexpr std::array<char, 16> kHex{'0', '1', '2', '3', '4', '5', '6', '7',
                                             '8', '9', 'a', 'b', 'c', 'd', 'e', 'f'};
  std::string out;
  out.reserve(2 * bytes);
  for (const char c : raw) {
    const auto b = static_cast<unsigned char>(c);
    out.push_back(kHex[b >> 4U]);
    out.push_back(kHex[b & 15U]);
  }
  return out;
}

bool constant_time_equal(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  }
  return diff == 0;
}

bool password_matches(const std::string& password, const std::string& hash) {
  if (hash.empty() || password.empty()) return false;
  auto data = std::make_unique<crypt_data>();
  const char* out = crypt_r(password.c_str(), hash.c_str(), data.get());
  // A failed crypt_r returns nullptr or a string starting with '*' (never a valid hash).
  if (out == nullptr || out[0] == '*') return false;
  return constant_time_equal(out, hash);
}

Session& Sessions::create() {
  if (by_id_.size() >= kMaxSessions) {
    by_id_.erase(order_.back().id);
    order_.pop_back();
  }
  order_.push_front(Session{random_hex(16), random_hex(16), Role::Viewer});
  by_id_[order_.front().id] = order_.begin();
  return order_.front();
}

Session* Sessions::find(const std::string& id) {
  const auto it = by_id_.find(id);
  if (it == by_id_.end()) return nullptr;
  order_.splice(order_.begin(), order_, it->second);
  return &order_.front();
}

Session& Sessions::create_operator() {
  Session& s = create();
  s.role = Role::Operator;
  return s;
}

Session* Sessions::login_with_token(const std::string& token) {
  if (!constant_time_equal(token, token_)) return nullptr;
  return &create_operator();
}

}  // namespace shake::web
