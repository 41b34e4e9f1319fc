// The fault cases of the daemon's fault-injection tests (a campaign's identification, a single
// play), and the check of the fault event a subscribed client gets.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <ostream>
#include <string>
#include <vector>

#include "daemon_process.hpp"

namespace shake::test {

struct InjectedFault {
  const char* label;
  std::string fault;               ///< the rig's `faults:` entry, without its time
  std::vector<std::string> names;  ///< fault names the trip may carry
  const char* actuator;            ///< the actuator it must name, or "" for a rig-wide one
  double time_s = 9.0;             ///< rig time of the fault, where the test lets the case say
};

inline void PrintTo(const InjectedFault& c, std::ostream* os) {
  *os << c.label;
}

/// Waits for the fault event on `events` and checks it against `c`: one of its names, with its
/// action and evidence, naming its actuator. Returns the fault's name; empty (a failure) when
/// none came.
inline std::string expect_fault_event(UnixClient& events, const InjectedFault& c) {
  json fault;
  if (!wait_event(events, [&](const json& e) {
        fault = e;
        return e["event"] == "fault";
      })) {
    ADD_FAILURE() << c.label << ": no fault event";
    return "";
  }
  const std::string name = fault["fault"].get<std::string>();
  EXPECT_NE(std::find(c.names.begin(), c.names.end(), name), c.names.end()) << fault.dump();
  EXPECT_TRUE(fault.contains("action") && fault.contains("evidence")) << fault.dump();
  if (*c.actuator != '\0') {
    EXPECT_EQ(fault["actuator_name"], c.actuator) << fault.dump();
  }
  return name;
}

/// After the trip: status says the latched fault `name`, the log says it was latched; once the
/// fault's 0.5 s of rig time are over (reset's own ramp-down outlasts them) `reset`, then
/// `hydraulics on`, bring the rig back to armed with no fault.
inline void expect_latched_then_reset_recovers(UnixClient& op, const DaemonProcess& d,
                                               const std::string& name) {
  json s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "fault");
  EXPECT_EQ(s["fault"], name);
  EXPECT_EQ(s["fault_detail"]["fault"], name) << s.dump();
  EXPECT_NE(d.log().find("fault latched: " + name), std::string::npos) << d.log();
  if (s["fault_detail"].value("action", "") == "hydraulics_off") {
    // The trip cut the supply: status follows the supply stage, not the last request.
    EXPECT_EQ(s["hydraulics"], "off") << s.dump();
  }
  if (name == "valve_stuck") {
    // Not seen with the pressure off: refused until the operator says the valve was checked.
    const json refused = request(op, {{"cmd", "reset"}});
    EXPECT_EQ(error_code(refused), "reset_failed") << refused.dump();
    EXPECT_NE(error_message(refused).find("reset with valve_checked"), std::string::npos)
        << refused.dump();
    EXPECT_EQ(request(op, {{"cmd", "status"}})["fault"], name) << "still latched";
  }
  const json reset = request(op, {{"cmd", "reset"}, {"valve_checked", name == "valve_stuck"}});
  ASSERT_EQ(reset["ok"], true) << reset.dump() << d.log();
  ASSERT_EQ(request(op, {{"cmd", "hydraulics"}, {"state", "on"}})["ok"], true) << d.log();
  s = request(op, {{"cmd", "status"}});
  EXPECT_EQ(s["state"], "armed") << s.dump();
  EXPECT_EQ(s["fault"], nullptr);
}

}  // namespace shake::test
