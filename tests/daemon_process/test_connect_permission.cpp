// A user the socket shuts out is told why and what to do, not asked whether shaketabled runs.
#include <gtest/gtest.h>
#include <pwd.h>
#include <unistd.h>

#include "daemon_process.hpp"

namespace shake::test::connect_permission_test {
namespace {

TEST(ConnectPermission, AUserTheOwnerOnlySocketShutsOutIsToldWhoMayConnect) {
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr || getuid() != 0 || run_process("command -v setpriv").exit_code != 0) {
    GTEST_SKIP() << "needs root, setpriv and a user nobody";
  }
  DaemonProcess d;  // no socket_group: a socket only its owner (root here) may use
  const auto r = run_process("setpriv --reuid=nobody --regid=" + std::to_string(nobody->pw_gid) +
                             " --clear-groups " + SHAKECTL + " --socket " + d.socket() + " status");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("Permission denied"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the socket is its owner's only"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("is shaketabled running?"), std::string::npos)
      << "it runs: that is not the question\n"
      << r.output;
}

}  // namespace
}  // namespace shake::test::connect_permission_test
