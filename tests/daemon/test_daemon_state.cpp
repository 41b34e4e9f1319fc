// State guards: each command in each state, and the refusal names the state.
#include <gtest/gtest.h>

#include "daemon/lib/daemon_state.hpp"
#include "daemon/lib/protocol.hpp"

namespace shake::daemon {
namespace {

TEST(DaemonState, MotionJobsNeedArmed) {
  for (const char* job : {"identify", "play", "iterate", "campaign"}) {
    EXPECT_FALSE(refusal(DaemonState::Armed, job).has_value()) << job;
    for (auto s :
         {DaemonState::Idle, DaemonState::Running, DaemonState::Computing, DaemonState::Fault}) {
      const auto why = refusal(s, job);
      ASSERT_TRUE(why.has_value()) << job << " in " << state_name(s);
      EXPECT_NE(why->find(std::string("state ") + state_name(s)), std::string::npos) << *why;
    }
  }
}

TEST(DaemonState, StopOnlyWhileBusyResetOnlyInFault) {
  EXPECT_FALSE(refusal(DaemonState::Running, "stop").has_value());
  EXPECT_FALSE(refusal(DaemonState::Computing, "stop").has_value());
  EXPECT_TRUE(refusal(DaemonState::Armed, "stop").has_value());
  EXPECT_FALSE(refusal(DaemonState::Fault, "reset").has_value());
  EXPECT_TRUE(refusal(DaemonState::Armed, "reset").has_value());
  EXPECT_TRUE(refusal(DaemonState::Running, "hydraulics").has_value());
}

TEST(DaemonState, StatusIsAlwaysAllowed) {
  for (auto s : {DaemonState::Idle, DaemonState::Armed, DaemonState::Running,
                 DaemonState::Computing, DaemonState::Fault}) {
    EXPECT_FALSE(refusal(s, "status").has_value());
    EXPECT_FALSE(refusal(s, "subscribe").has_value());
  }
}

TEST(DaemonState, EveryProtocolCommandHasARule) {
  for (const auto& c : command_specs()) {
    const auto why = refusal(DaemonState::Armed, c.name);
    if (why) {
      EXPECT_EQ(why->find("no state rule"), std::string::npos) << c.name;
    }
  }
}

}  // namespace
}  // namespace shake::daemon
