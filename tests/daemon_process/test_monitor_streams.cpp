// Monitor streams of the real daemon under load: memory stays flat and `status` fast with 50
// stalled monitor clients (who are cut off once they take nothing), a stream counts every
// sample it lost in gap lines and in `monitor_end`, and SIGTERM ends every stream with complete
// lines and its `monitor_end`.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>

#include "daemon_process.hpp"
#include "monitor_client.hpp"

namespace shake::test::monitor_streams_test {
namespace {

json campaign_request(const std::string& ref, const fs::path& out, int iterations) {
  return {{"id", "camp"},       {"cmd", "campaign"},       {"reference", ref},
          {"identify", true},   {"method", "traditional"}, {"iterations", iterations},
          {"out", out.string()}};
}

TEST(DaemonMonitor, FiftyStalledMonitorsKeepMemoryFlatAndStatusFastThenAreCutOff) {
  // One user's 52 connections: past the default share of 16 per user (test_connection_limits).
  DaemonProcess d(test_rig_text("  max_connections_per_user: 64\n"));
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket()), op(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  // The same campaign once without monitors: the heap it needs is touched once and kept (the
  // daemon never trims it), so the peak after it is the baseline the monitors add to.
  const json first = request(c, campaign_request(ref, d.dir() / "camp0", 1));
  ASSERT_EQ(first["ok"], true) << first.dump();
  const std::uint64_t before_kib = proc_status_kib(d.pid(), "VmHWM");
  ASSERT_GT(before_kib, 0u);

  // 50 clients ask for the heaviest stream, read the reply, and then never read again.
  std::vector<std::unique_ptr<UnixClient>> stalled;
  for (int i = 0; i < 50; ++i) {
    stalled.push_back(std::make_unique<UnixClient>(d.socket()));
    ASSERT_EQ(request(*stalled.back(), monitor_request(1000))["ok"], true) << i;
  }
  const auto t_monitors = std::chrono::steady_clock::now();
  c.send_line(campaign_request(ref, d.dir() / "camp", 1).dump());
  // One of them reads again after a while: it must find complete lines and the samples it
  // missed counted as the client's (its buffer was full).
  StreamCheck woke(1, 45);
  std::thread waker([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    std::uint64_t samples_at_gap = 0;
    while (const auto line = stalled[0]->read_line(std::chrono::seconds(20))) {
      woke.line(*line);
      if (woke.gap_client > 0 && samples_at_gap == 0) samples_at_gap = woke.samples;
      if (samples_at_gap > 0 && woke.samples > samples_at_gap + 10) break;
    }
  });
  std::vector<double> latency_ms;
  std::uint64_t peak_kib = 0;
  // 50 x 256 KiB of stream budget, and what rounding to 16 KiB chunks and the batches add.
  constexpr std::uint64_t kAllowedGrowthKib = 24 * 1024;
  std::optional<std::string> reply;
  while (!reply) {
    const auto t0 = std::chrono::steady_clock::now();
    const json s = request(op, {{"cmd", "status"}}, std::chrono::milliseconds(5000));
    latency_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ASSERT_EQ(s["ok"], true) << s.dump();
    peak_kib = std::max(peak_kib, proc_status_kib(d.pid(), "VmHWM"));
    if (peak_kib > before_kib + 8 * kAllowedGrowthKib) {
      // Stop early (and kill the daemon) rather than let an unbounded daemon eat the machine.
      d.stop(SIGKILL);
      waker.join();
      FAIL() << "the daemon grew without bound: " << before_kib << " -> " << peak_kib << " KiB";
    }
    reply = c.read_line(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(json::parse(*reply)["id"], "camp") << *reply;
  peak_kib = std::max(peak_kib, proc_status_kib(d.pid(), "VmHWM"));
  std::sort(latency_ms.begin(), latency_ms.end());
  std::printf(
      "50 stalled monitors of 45 signals at 1 kHz through a campaign: peak %.1f -> "
      "%.1f MiB; status %zu replies, median %.1f ms, slowest %.1f ms\n",
      static_cast<double>(before_kib) / 1024.0, static_cast<double>(peak_kib) / 1024.0,
      latency_ms.size(), latency_ms[latency_ms.size() / 2], latency_ms.back());
  EXPECT_LT(peak_kib, before_kib + kAllowedGrowthKib);
  EXPECT_GT(latency_ms.size(), 5u);
  EXPECT_LT(latency_ms.back(), 1000.0) << "status waited for the stalled clients";
  // Pressure off makes the (virtual) rig tick again, so that the woken stream goes on.
  EXPECT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "off"}})["ok"], true);
  waker.join();
  EXPECT_TRUE(woke.errors.empty()) << report(woke);
  EXPECT_GT(woke.gap_client, 0u) << report(woke);

  // The others took nothing for longer than the daemon waits (5 s): they were disconnected.
  // What they find is what the kernel had buffered, then the end.
  std::this_thread::sleep_until(t_monitors + std::chrono::seconds(7));
  StreamCheck cut(1, 45);
  std::optional<std::string> last;
  while (auto line = stalled[1]->read_line(std::chrono::seconds(3))) {
    if (last) cut.line(*last);  // the very last line may be cut short by the disconnect
    last = std::move(line);
  }
  EXPECT_TRUE(stalled[1]->eof()) << "a client that takes nothing is disconnected";
  EXPECT_GT(cut.samples, 0u);
  EXPECT_TRUE(cut.errors.empty()) << report(cut);
  EXPECT_NE(d.log().find("took nothing for"), std::string::npos) << d.log();
  EXPECT_EQ(request(op, {{"cmd", "status"}})["ok"], true) << "the daemon serves on";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonMonitor, AStreamCountsWhatItLostInVirtualTime) {
  // Virtual time runs the rig tens of times faster than real time: a 1 kHz stream of 45
  // signals is then more than a client (or the telemetry thread) can take. What is lost must
  // be said, sample for sample.
  DaemonProcess d;
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket()), mon(d.socket()), light(d.socket());
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  const json m = request(mon, monitor_request(1000, 20.0));
  ASSERT_EQ(m["ok"], true) << m.dump();
  const json l = request(light, monitor_request(100, 20.0, {"X1.drive", "T1_X1.valve"}));
  ASSERT_EQ(l["decimation"], 10);
  c.send_line(campaign_request(ref, d.dir() / "camp", 1).dump());
  StreamCheck heavy(1, 45), thin(10, 2);
  std::thread t([&] { read_stream(light, thin); });
  read_stream(mon, heavy);
  t.join();
  std::printf("virtual time, 20 s of rig time: 45 signals at 1 kHz: %s; 2 signals at 100 Hz: %s\n",
              report(heavy).c_str(), report(thin).c_str());
  for (StreamCheck* s : {&heavy, &thin}) {
    s->check_totals();
    EXPECT_TRUE(s->errors.empty()) << report(*s);
    EXPECT_EQ(s->end.value("reason", ""), "duration") << s->end.dump();
  }
  EXPECT_EQ(heavy.samples + heavy.gap_samples, 20000u) << "every tick of 20 s, sent or counted";
  EXPECT_EQ(thin.samples + thin.gap_samples, 2000u);
  const json r = request(c, {{"cmd", "status"}});
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonMonitor, AConnectionMayHaveEightStreamsAndTheNinthIsRefused) {
  DaemonProcess d;
  UnixClient c(d.socket());
  for (int i = 0; i < 8; ++i) {
    ASSERT_EQ(request(c, monitor_request(50, 0.2, {"X1.drive"}))["ok"], true) << i;
  }
  const json ninth = request(c, monitor_request(50, 0.2, {"X1.drive"}));
  EXPECT_EQ(error_code(ninth), "too_many_streams") << ninth.dump();
  EXPECT_NE(error_message(ninth).find("8 monitor streams"), std::string::npos) << ninth.dump();
  // The rig stands still (virtual time, idle): the streams end on the wall clock.
  int ended = 0;
  EXPECT_TRUE(wait_event(
      c, [&](const json& e) { return e["event"] == "monitor_end" && ++ended == 8; },
      std::chrono::seconds(10)));
  const json again = request(c, monitor_request(50, 0.2, {"X1.drive"}));
  EXPECT_EQ(again["ok"], true) << "once they ended, the connection may start another";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

TEST(DaemonMonitor, SigtermEndsEveryStreamWithCompleteLinesAndMonitorEnd) {
  DaemonProcess d;
  const std::string ref = d.make_reference(3.0);
  UnixClient c(d.socket()), events(d.socket()), heavy(d.socket()), thin(d.socket());
  ASSERT_EQ(request(events, {{"cmd", "subscribe"}})["ok"], true);
  ASSERT_EQ(request(c, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true);
  ASSERT_EQ(request(heavy, monitor_request(1000))["ok"], true);
  ASSERT_EQ(request(thin, monitor_request(50, std::nullopt, {"X1.drive"}))["ok"], true);
  c.send_line(campaign_request(ref, d.dir() / "camp", 3).dump());

  StreamCheck h(1, 45), t(20, 1);
  std::vector<std::string> event_lines;
  std::atomic<bool> in_run{false};
  // The streams run from before identification to the SIGTERM in iter_0: 40 s under TSan alone,
  // 81 s beside another build, past read_stream's default 60 s. While the job computes (the
  // FRF, the first drive) the virtual-time rig stands still and no line comes: under TSan
  // beside a build that took over the 10 s a reader waits per line by default, and the
  // readers gave up before the daemon's end lines came (no monitor_end on either stream).
  // Each waits up to the whole budget for a line; a dead stream still ends the test then.
  constexpr std::chrono::minutes kWholeStream{4};
  std::thread reader_h([&] { read_stream(heavy, h, kWholeStream, kWholeStream); });
  std::thread reader_t([&] { read_stream(thin, t, kWholeStream, kWholeStream); });
  std::thread reader_e([&] {
    while (auto line = events.read_line(kWholeStream)) {
      const json e = json::parse(*line, nullptr, false);
      if (e.value("event", "") == "progress" && e.value("stage", "") == "iter_0") in_run = true;
      event_lines.push_back(*line);
    }
  });
  while (!in_run) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(d.stop(SIGTERM), 0) << d.log();
  reader_h.join();
  reader_t.join();
  reader_e.join();
  for (StreamCheck* s : {&h, &t}) {
    s->check_totals();
    EXPECT_TRUE(s->errors.empty()) << report(*s);
    EXPECT_EQ(s->end.is_object() ? s->end.value("reason", "") : "", "shutdown") << s->end.dump();
    EXPECT_GT(s->samples, 0u);
  }
  bool job_ended = false;
  for (const auto& line : event_lines) {
    const json e = json::parse(line, nullptr, false);
    ASSERT_FALSE(e.is_discarded()) << "an event line cut short: " << line;
    if (e.value("event", "") == "job" && e.value("job", "") == "campaign") job_ended = true;
  }
  EXPECT_TRUE(job_ended) << "the subscriber got the campaign's end before the connection closed";
}

}  // namespace
}  // namespace shake::test::monitor_streams_test
