// Every line the daemon logs has one pattern, whichever thread wrote it (issue 24: the socket
// thread's were said to differ): the socket thread refusing a connection and answering a
// request, the supervisor's state changes, the job thread's hydraulics, the shutdown.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include "daemon_process.hpp"

namespace shake::test::log_lines_test {
namespace {

TEST(DaemonLogLines, EveryThreadLogsInTheSamePattern) {
  DaemonProcess d(test_rig_text("  max_connections_per_user: 1\n"));
  {
    UnixClient a(d.socket());
    ASSERT_EQ(request(a, {{"cmd", "hydraulics"}, {"state", "low"}})["ok"], true);
    UnixClient refused(d.socket());  // the socket thread: "connection refused (...)"
    (void)refused.read_line(std::chrono::seconds(5));
  }
  ASSERT_EQ(d.stop(), 0) << d.log();
  const std::string log = d.log();
  EXPECT_NE(log.find("connection refused"), std::string::npos) << log;
  EXPECT_NE(log.find("'hydraulics' from"), std::string::npos) << log;
  EXPECT_NE(log.find("shaketabled stopped"), std::string::npos) << log;
  const std::regex pattern(
      R"(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d\.\d{3} (trace|debug|info|warning|error|critical) .+)");
  std::istringstream lines(log);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    EXPECT_TRUE(std::regex_match(line, pattern)) << "line " << count + 1 << ": " << line;
  }
  EXPECT_GT(count, 5);
}

}  // namespace
}  // namespace shake::test::log_lines_test
