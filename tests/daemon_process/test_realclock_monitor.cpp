// On the real clock: 10 monitor clients of 45 signals at 1 kHz for 3 s get every sample, no
// gap. Label `realclock`: run alone (RUN_SERIAL), since on a loaded machine the test's own
// readers compete with the daemon for the two cores.
#include <gtest/gtest.h>

#include <memory>
#include <thread>

#include "daemon_process.hpp"
#include "monitor_client.hpp"

namespace shake::test::realclock_monitor_test {
namespace {

TEST(DaemonMonitor, TenHeavyStreamsLoseNothingOnTheRealClock) {
  DaemonProcess::Launch real_clock;
  real_clock.virtual_time = false;
  DaemonProcess d(test_rig_text(), real_clock);
  constexpr int kClients = 10;
  constexpr double kSeconds = 3.0;
  std::vector<std::unique_ptr<UnixClient>> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.push_back(std::make_unique<UnixClient>(d.socket()));
    ASSERT_EQ(request(*clients.back(), monitor_request(1000, kSeconds))["ok"], true) << i;
  }
  std::vector<StreamCheck> checks(kClients, StreamCheck(1, 45));
  std::vector<std::thread> readers;
  for (std::size_t i = 0; i < checks.size(); ++i) {
    readers.emplace_back([&, i] { read_stream(*clients[i], checks[i], std::chrono::seconds(30)); });
  }
  for (auto& t : readers) t.join();
  for (int i = 0; i < kClients; ++i) {
    StreamCheck& s = checks[static_cast<std::size_t>(i)];
    s.check_totals();
    EXPECT_TRUE(s.errors.empty()) << i << ": " << report(s);
    EXPECT_EQ(s.gap_lines, 0u) << i << ": " << report(s);
    EXPECT_EQ(s.samples, 3000u) << i << ": " << report(s);
  }
  std::printf("real clock, %d clients x 45 signals at 1 kHz for %.0f s: client 0 %s\n", kClients,
              kSeconds, report(checks[0]).c_str());
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::realclock_monitor_test
