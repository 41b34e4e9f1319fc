// The scopes' envelopes: what a screen draws keeps every peak of the full-rate samples.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "daemon/web/scope_envelope.hpp"
#include "daemon/web/web_options.hpp"

namespace shake::web {
namespace {

TEST(ScopeEnvelope, EachBucketIsTheMinAndMaxOfItsTicks) {
  ScopeEnvelope e("channels", {"X1.response"}, 10);
  for (std::uint64_t tick = 0; tick < 30; ++tick) {
    e.add(tick, 1e-3 * static_cast<double>(tick), {static_cast<double>(tick % 10)});
  }
  e.add(30, 0.030, {0.0});  // closes the third bucket
  const auto frame = e.take_frame();
  ASSERT_TRUE(frame);
  ASSERT_EQ((*frame)["t"].size(), 3u);
  for (std::size_t b = 0; b < 3; ++b) {
    EXPECT_DOUBLE_EQ((*frame)["min"][0][b].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ((*frame)["max"][0][b].get<double>(), 9.0);
    EXPECT_NEAR((*frame)["t"][b].get<double>(), 0.01 * static_cast<double>(b), 1e-12);
  }
  EXPECT_FALSE(e.take_frame()) << "nothing new";
}

TEST(ScopeEnvelope, AOneTickSpikeSurvivesTheReduction) {
  // A 1 kHz sine of 0.1 g with a 1 g spike on one tick: 100 buckets a second keep it.
  ScopeEnvelope e("channels", {"X1.response"}, 10);
  for (std::uint64_t tick = 0; tick <= 1000; ++tick) {
    const double t = 1e-3 * static_cast<double>(tick);
    const double v = 0.1 * std::sin(2 * std::numbers::pi * 3 * t) + (tick == 457 ? 1.0 : 0.0);
    e.add(tick, t, {v});
  }
  const auto frame = e.take_frame();
  ASSERT_TRUE(frame);
  EXPECT_EQ((*frame)["t"].size(), 100u);
  double peak = 0;
  for (const auto& v : (*frame)["max"][0]) peak = std::max(peak, v.get<double>());
  EXPECT_NEAR(peak, 1.0 + 0.1 * std::sin(2 * std::numbers::pi * 3 * 0.457), 1e-12);
}

TEST(ScopeEnvelope, LostSamplesBreakTheTraceAndNullsStayNull) {
  ScopeEnvelope e("channels", {"X1.reference", "X1.response"}, 10);
  for (std::uint64_t tick = 0; tick < 10; ++tick)
    e.add(tick, 1e-3 * static_cast<double>(tick), {std::nullopt, 1.0});
  // 50 ticks missing (the daemon's gap event says so), then samples again.
  e.add_lost(50);
  for (std::uint64_t tick = 60; tick < 71; ++tick)
    e.add(tick, 1e-3 * static_cast<double>(tick), {0.5, 2.0});
  const auto frame = e.take_frame();
  ASSERT_TRUE(frame);
  const auto& t = (*frame)["t"];
  ASSERT_EQ(t.size(), 3u) << "the first bucket, a hole, the bucket of ticks 60-69";
  EXPECT_TRUE((*frame)["min"][0][0].is_null()) << "a reference outside a control run";
  EXPECT_TRUE((*frame)["max"][1][1].is_null()) << "the hole";
  EXPECT_DOUBLE_EQ((*frame)["max"][1][2].get<double>(), 2.0);
  EXPECT_EQ((*frame)["lost_daemon"], 50);
}

TEST(ScopeEnvelope, APageServedLateLosesItsOldestBucketsNotTheConsolesMemory) {
  ScopeEnvelope e("channels", {"s"}, 1);
  const auto n = static_cast<std::uint64_t>(ScopeEnvelope::kMaxPending + 500);
  for (std::uint64_t tick = 0; tick <= n; ++tick)
    e.add(tick, 1e-3 * static_cast<double>(tick), {static_cast<double>(tick)});
  EXPECT_EQ(e.dropped_buckets(), 500u);
  const auto frame = e.take_frame();
  EXPECT_EQ((*frame)["t"].size(), ScopeEnvelope::kMaxPending);
  EXPECT_DOUBLE_EQ((*frame)["min"][0][0].get<double>(), 500.0);
}

TEST(ConsoleListen, AddressesAndPorts) {
  std::string error;
  auto a = parse_listen("127.0.0.1:9000", error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->authority(), "127.0.0.1:9000");
  EXPECT_TRUE(a->loopback());
  a = parse_listen(":0", error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->host, "127.0.0.1");
  a = parse_listen("[::1]:8080", error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->authority(), "[::1]:8080");
  EXPECT_TRUE(a->loopback());
  EXPECT_FALSE(parse_listen("127.0.0.1", error));
  EXPECT_NE(error.find("HOST:PORT"), std::string::npos);
  EXPECT_FALSE(parse_listen("127.0.0.1:99999", error));
  EXPECT_FALSE(parse_listen("127.0.0.1:80x", error));
}

TEST(ConsoleListen, AWiderBindNeedsPublic) {
  auto p = parse_web_options({"--socket", "/run/s.sock", "--listen", "192.168.1.5:8080"});
  EXPECT_FALSE(p.options);
  EXPECT_NE(p.message.find("--public"), std::string::npos) << p.message;
  p = parse_web_options({"--socket", "/run/s.sock", "--listen", "192.168.1.5:8080", "--public"});
  ASSERT_TRUE(p.options) << p.message;
  EXPECT_FALSE(p.options->listen.loopback());
  p = parse_web_options({"--socket", "/run/s.sock"});
  ASSERT_TRUE(p.options) << p.message;
  EXPECT_EQ(p.options->listen.authority(), "127.0.0.1:8080");
  EXPECT_FALSE(parse_web_options({}).options) << "--socket is required";
}

}  // namespace
}  // namespace shake::web
