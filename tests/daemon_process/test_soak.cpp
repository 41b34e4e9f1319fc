// A soak on the real daemon: back-to-back runs with seeded random operator commands between
// and during them (hydraulics on/off, play, stop, abort, set, status, bad lines, disconnects),
// from three clients. After every step: each reply is well-formed, the state machine is
// consistent with the hydraulics and the servo, no fault latches without a cause (none is
// injected), the daemon's memory stays flat and no partial file is left. Seeded: a failure
// prints the seed and step, and replays the same. SHAKE_SOAK_STEPS sets the length (CI: 150).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>

#include "daemon_process.hpp"

namespace shake::test::soak_test {
namespace {

long resident_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  long value = 0;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> value;
      return value;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

/// The refusals an operator's random commands may meet; anything else is a defect.
const std::set<std::string> kErrors = {"wrong_state",      "busy",       "no_drive",
                                       "bad_value",        "queue_full", "limits_exceeded",
                                       "run_ended", /* a play or pressurising stopped or aborted */
                                       "hydraulics_failed"};

/// A client with at most one request in flight (a job's reply may come much later).
struct Operator {
  std::unique_ptr<UnixClient> conn;
  std::optional<std::string> waiting;  ///< the command whose reply is due
};

TEST(DaemonSoak, RandomOperatorCommandsBetweenBackToBackRunsKeepEveryInvariant) {
  const char* env = std::getenv("SHAKE_SOAK_STEPS");
  const int steps = env != nullptr ? std::atoi(env) : 150;
  const unsigned seed = 20261215;
  std::mt19937 rng(seed);
  DaemonProcess d;
  // A drive to play: one short campaign (identification, one adaptive iteration).
  const std::string ref = d.make_reference(2.0);
  {
    UnixClient c(d.socket());
    ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
    const json camp = request(c,
                              {{"cmd", "campaign"},
                               {"reference", ref},
                               {"out", (d.dir() / "camp").string()},
                               {"identify", true},
                               {"iterations", 1}},
                              std::chrono::milliseconds(120000));
    ASSERT_EQ(camp["ok"], true) << camp.dump() << d.log();
  }
  std::array<Operator, 3> ops;
  for (auto& o : ops) o.conn = std::make_unique<UnixClient>(d.socket());
  long rss_after_warmup = 0, rss_peak = 0;
  int plays = 0, completed = 0;

  const auto check_reply = [&](const std::string& cmd, const std::string& line, int step) {
    json r;
    ASSERT_NO_THROW(r = json::parse(line)) << "step " << step << ": " << line;
    if (r.value("ok", false)) {
      if (cmd == "play") ++completed;
      return;
    }
    const std::string code = error_code(r);
    EXPECT_EQ(kErrors.count(code), 1u)
        << "seed " << seed << " step " << step << " " << cmd << ": " << line;
  };

  for (int step = 0; step < steps; ++step) {
    Operator& o = ops[rng() % ops.size()];
    if (o.waiting) {
      const auto line = o.conn->read_line(std::chrono::seconds(60));
      ASSERT_TRUE(line) << "seed " << seed << " step " << step << ": no reply to " << *o.waiting
                        << "\n"
                        << d.log();
      check_reply(*o.waiting, *line, step);
      o.waiting.reset();
    }
    const auto pick = static_cast<unsigned>(rng() % 100);
    std::string cmd;
    json req;
    if (pick < 30) {
      cmd = "play", req = {{"cmd", "play"}};
      ++plays;
    } else if (pick < 40) {
      cmd = "hydraulics", req = {{"cmd", "hydraulics"}, {"state", rng() % 3 ? "on" : "off"}};
    } else if (pick < 50) {
      cmd = "stop", req = {{"cmd", "stop"}};
    } else if (pick < 57) {
      cmd = "abort", req = {{"cmd", "abort"}};
    } else if (pick < 67) {
      const double kp = 6.0 + static_cast<double>(rng() % 1000) / 100.0;  // 6..16
      cmd = "set", req = {{"cmd", "set"}, {"path", "servo.gains.x.kp"}, {"value", kp}};
    } else if (pick < 72) {
      cmd = "set", req = {{"cmd", "set"}, {"path", "servo.gains.x.ka"}, {"value", 1e6}};
    } else if (pick < 80) {
      // A bad line: garbage, an unknown command, a field out of range.
      const char* bad[] = {"{not json", R"({"cmd":"shake-harder"})",
                           R"({"cmd":"iterate","iterations":4294967297})"};
      ASSERT_TRUE(o.conn->send_line(bad[rng() % 3]));
      const auto line = o.conn->read_line(std::chrono::seconds(10));
      ASSERT_TRUE(line) << "step " << step;
      const json r = json::parse(*line);
      EXPECT_FALSE(r.value("ok", true)) << *line;
      continue;
    } else if (pick < 85) {
      o.conn = std::make_unique<UnixClient>(d.socket());  // hang up, a reply due or not
      o.waiting.reset();
      continue;
    } else {
      cmd = "status", req = {{"cmd", "status"}};
    }
    req["id"] = step;
    ASSERT_TRUE(o.conn->send_line(req.dump()));
    if (cmd == "play" || cmd == "hydraulics") {
      o.waiting = cmd;  // a job: its reply comes when it ends; other clients go on meanwhile
    } else {
      const auto line = o.conn->read_line(std::chrono::seconds(10));
      ASSERT_TRUE(line) << "seed " << seed << " step " << step << ": " << cmd;
      check_reply(cmd, *line, step);
    }

    // Invariants, from a fresh look.
    UnixClient look(d.socket());
    const json s = request(look, {{"cmd", "status"}});
    ASSERT_TRUE(s.value("ok", false)) << "step " << step << ": " << s.dump() << d.log();
    EXPECT_EQ(s["fault"], nullptr) << "seed " << seed << " step " << step << ": " << s.dump();
    const std::string state = s["state"];
    if (state == "armed" || state == "running") {
      EXPECT_EQ(s["hydraulics"], "high") << "step " << step << ": " << s.dump();
      EXPECT_NE(s["servo_mode"], "off") << "step " << step << ": " << s.dump();
    }
    if (state == "idle") {
      EXPECT_TRUE(s["job"].is_null()) << "step " << step << ": " << s.dump();
    }
    if (state == "running") {
      EXPECT_FALSE(s["run"].is_null()) << s.dump();
    }
    const long rss = resident_kib(d.pid());
    if (step == steps / 4) rss_after_warmup = rss;
    rss_peak = std::max(rss_peak, rss);
  }
  for (auto& o : ops) {
    if (!o.waiting) continue;
    const auto line = o.conn->read_line(std::chrono::seconds(60));
    ASSERT_TRUE(line) << *o.waiting;
    check_reply(*o.waiting, *line, steps);
  }
  // Memory flat: what the first quarter reached, give or take the allocator's slack.
  EXPECT_LT(rss_peak - rss_after_warmup, 16 * 1024)
      << "KiB: after warm-up " << rss_after_warmup << ", peak " << rss_peak;
  // Every file whole: no partial file left, the campaign's summary still parses.
  for (const auto& e : fs::recursive_directory_iterator(d.dir())) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  const json summary = json::parse(read_file(d.dir() / "camp" / "summary.json"));
  EXPECT_TRUE(summary.contains("iterations")) << summary.dump();
  std::printf("soak: %d steps (seed %u), %d plays asked, %d completed, RSS %ld -> %ld KiB\n", steps,
              seed, plays, completed, rss_after_warmup, rss_peak);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::soak_test
