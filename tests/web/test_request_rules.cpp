// What the console accepts of a browser: Host, Origin, cookies, the token in a URL, and which
// commands a session may forward (the daemon's rule: anyone stops, motion users move).
#include <gtest/gtest.h>

#include "daemon/web/request_rules.hpp"

namespace shake::web {
namespace {

ListenAddress loopback(std::uint16_t port) {
  return {"127.0.0.1", port};
}

TEST(ConsoleHost, LoopbackNamesAreTheConsolesOnlyWithItsPort) {
  const auto l = loopback(8080);
  EXPECT_TRUE(host_allowed("127.0.0.1:8080", l));
  EXPECT_TRUE(host_allowed("localhost:8080", l));
  EXPECT_TRUE(host_allowed("LOCALHOST:8080", l));
  EXPECT_TRUE(host_allowed("[::1]:8080", l));
  // DNS rebinding: a foreign name that resolves to 127.0.0.1 still names another site.
  EXPECT_FALSE(host_allowed("evil.example:8080", l));
  EXPECT_FALSE(host_allowed("127.0.0.1:8081", l));
  EXPECT_FALSE(host_allowed("127.0.0.1", l));
  EXPECT_FALSE(host_allowed("", l));
}

TEST(ConsoleHost, APublicBindAcceptsItsOwnAddressOnly) {
  const ListenAddress l{"192.168.10.5", 8080};
  EXPECT_TRUE(host_allowed("192.168.10.5:8080", l));
  EXPECT_FALSE(host_allowed("localhost:8080", l));
  EXPECT_FALSE(host_allowed("rig-pc:8080", l));
}

TEST(ConsoleOrigin, TheWebSocketNeedsThePagesOwnOrigin) {
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080", true));
  EXPECT_FALSE(origin_allowed("http://evil.example", "127.0.0.1:8080", true));
  EXPECT_FALSE(origin_allowed("https://127.0.0.1:8080", "127.0.0.1:8080", true));
  EXPECT_FALSE(origin_allowed("null", "127.0.0.1:8080", true));
  EXPECT_FALSE(origin_allowed(std::nullopt, "127.0.0.1:8080", true));
  // A plain request without Origin (older browsers on same-origin GETs) is left to the CSRF
  // token; a foreign one is refused.
  EXPECT_TRUE(origin_allowed(std::nullopt, "127.0.0.1:8080", false));
  EXPECT_FALSE(origin_allowed("http://evil.example", "127.0.0.1:8080", false));
}

TEST(ConsoleCookie, TheSessionCookieIsFoundAmongOthers) {
  EXPECT_EQ(cookie_value("a=1; shaketable_session=abc; b=2", "shaketable_session"), "abc");
  EXPECT_EQ(cookie_value("shaketable_session=abc", "shaketable_session"), "abc");
  EXPECT_EQ(cookie_value("xshaketable_session=abc", "shaketable_session"), std::nullopt);
  EXPECT_EQ(cookie_value("", "shaketable_session"), std::nullopt);
}

TEST(ConsoleTarget, TheTokenIsReadFromTheQueryAndNeverLogged) {
  EXPECT_EQ(query_value("/?token=abc123", "token"), "abc123");
  EXPECT_EQ(query_value("/?x=1&token=abc123&y=2", "token"), "abc123");
  EXPECT_EQ(query_value("/", "token"), std::nullopt);
  EXPECT_EQ(target_path("/api/status?x=1"), "/api/status");
  EXPECT_EQ(redact("/?token=abc123"), "/?token=...");
  EXPECT_EQ(redact("/api/status"), "/api/status");
}

TEST(ConsoleCommands, AnyoneStopsAndAbortsOnlyAnOperatorOfAMotionUserMoves) {
  const nlohmann::json stop{{"cmd", "stop"}};
  const nlohmann::json on{{"cmd", "hydraulics"}, {"state", "on"}};
  EXPECT_EQ(check_command(stop, Role::Viewer, false), std::nullopt);
  EXPECT_EQ(check_command({{"cmd", "abort"}}, Role::Viewer, false), std::nullopt);
  EXPECT_EQ(check_command(on, Role::Operator, true), std::nullopt);
  const auto viewer = check_command(on, Role::Viewer, true);
  ASSERT_TRUE(viewer);
  EXPECT_EQ(viewer->status, 403);
  EXPECT_NE(viewer->message.find("token"), std::string::npos) << viewer->message;
  const auto not_motion = check_command(on, Role::Operator, false);
  ASSERT_TRUE(not_motion);
  EXPECT_EQ(not_motion->status, 403);
  EXPECT_NE(not_motion->message.find("not a motion user"), std::string::npos);
  for (const char* cmd : {"campaign", "identify", "play", "iterate", "set", "reset", "load-frf",
                          "load-reference", "save-frf"}) {
    EXPECT_TRUE(check_command({{"cmd", cmd}}, Role::Viewer, true)) << cmd;
    EXPECT_EQ(command_access(cmd), CommandAccess::Motion) << cmd;
  }
}

TEST(ConsoleCommands, WhatThePageNeverSendsIsRefused) {
  for (const char* cmd : {"subscribe", "monitor", "status", "shutdown", ""}) {
    const auto r = check_command({{"cmd", cmd}}, Role::Operator, true);
    ASSERT_TRUE(r) << cmd;
    EXPECT_EQ(r->status, 400);
  }
  EXPECT_TRUE(check_command(nlohmann::json::array(), Role::Operator, true));
  EXPECT_TRUE(check_command({{"cmd", 3}}, Role::Operator, true));
  // The console numbers requests; an id from the page could collide with its own.
  EXPECT_TRUE(check_command({{"cmd", "stop"}, {"id", 1}}, Role::Viewer, false));
}

}  // namespace
}  // namespace shake::web
