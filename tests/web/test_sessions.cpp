// Browser sessions, tokens and the operator password.
#include <gtest/gtest.h>

#include <set>

#include "daemon/web/sessions.hpp"

namespace shake::web {
namespace {

TEST(ConsoleSessions, ANewSessionIsAViewerWithItsOwnCsrfToken) {
  Sessions sessions("token");
  Session& s = sessions.create();
  EXPECT_EQ(s.role, Role::Viewer);
  EXPECT_EQ(s.id.size(), 32u);
  EXPECT_EQ(s.csrf.size(), 32u);
  EXPECT_NE(s.id, s.csrf);
  EXPECT_EQ(sessions.find(s.id), &s);
  EXPECT_EQ(sessions.find("nope"), nullptr);
}

TEST(ConsoleSessions, OnlyTheConsolesTokenMakesAnOperator) {
  Sessions sessions(random_hex(24));
  Session& s = sessions.create();
  EXPECT_EQ(sessions.login_with_token("wrong"), nullptr);
  EXPECT_EQ(sessions.login_with_token(""), nullptr);
  EXPECT_EQ(s.role, Role::Viewer);
  Session* op = sessions.login_with_token(sessions.login_token());
  ASSERT_NE(op, nullptr);
  EXPECT_EQ(op->role, Role::Operator);
  EXPECT_NE(op->id, s.id) << "a fresh session, not the one the browser came with";
  EXPECT_EQ(s.role, Role::Viewer);
}

TEST(ConsoleSessions, TheLeastRecentlyUsedIsForgottenPastTheBound) {
  Sessions sessions("t");
  const std::string first = sessions.create().id;
  const std::string second = sessions.create().id;
  for (std::size_t i = 2; i < Sessions::kMaxSessions; ++i) sessions.create();
  ASSERT_NE(sessions.find(first), nullptr);  // used: now the most recent
  sessions.create();
  EXPECT_EQ(sessions.size(), Sessions::kMaxSessions);
  EXPECT_NE(sessions.find(first), nullptr);
  EXPECT_EQ(sessions.find(second), nullptr);
}

TEST(ConsoleSessions, TokensAreRandomHex) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string t = random_hex(24);
    EXPECT_EQ(t.size(), 48u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos);
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(ConsolePassword, ASha512CryptHashMatchesItsPasswordOnly) {
  // `openssl passwd -6 -salt shaketable 'correct horse'` (and Python's crypt agree).
  const std::string hash =
      "$6$shaketable$7LU.AmYTwOEB8aEIIfAjZQhQlL/Pojqqt7KvAItI4PpLBl/"
      "rSFET.bcNyt97OAO8UEF4unSXD5RpX8W9YtBow0";
  EXPECT_TRUE(password_matches("correct horse", hash));
  EXPECT_FALSE(password_matches("correct horse ", hash));
  EXPECT_FALSE(password_matches("", hash));
  EXPECT_FALSE(password_matches("correct horse", ""));
  EXPECT_FALSE(password_matches("correct horse", "not a hash"));
}

TEST(ConsoleCompare, ConstantTimeEqualIsEquality) {
  EXPECT_TRUE(constant_time_equal("abc", "abc"));
  EXPECT_FALSE(constant_time_equal("abc", "abd"));
  EXPECT_FALSE(constant_time_equal("abc", "ab"));
  EXPECT_TRUE(constant_time_equal("", ""));
}

}  // namespace
}  // namespace shake::web
