// Helpers of the safety-monitor tests: the station's safety status in words.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "daemon/station/rig_session.hpp"
#include "earthquake_drive.hpp"

namespace shake::test {

/// "sensor_implausible at T1_X1 (displacement, parity): 0.00502 against 0.001".
inline std::string describe(const config::RigConfig& rig, const daemon::FaultRecord& f) {
  static const char* kSensor[] = {"displacement", "pressure", "acceleration"};
  std::vector<std::string> names;
  for (const auto& t : rig.tables)
    for (const auto& a : t.actuators) names.push_back(a.name);
  const auto& t = f.trip;
  std::string s = daemon::fault_name(t.code);
  if (t.actuator >= 0) s += " at " + names[static_cast<std::size_t>(t.actuator)];
  if (t.dof >= 0) {
    s += std::string(" of table ") + std::to_string(t.table) + " " +
         config::dof_name(static_cast<config::Dof>(t.dof));
  }
  if (t.sensor >= 0) s += std::string(" (") + kSensor[t.sensor] + ")";
  char buf[160];
  std::snprintf(buf, sizeof buf, " [%s]: %.4g against %.4g",
                control::safety::evidence_name(t.evidence), t.value, t.limit);
  return s + buf;
}

inline void print_margins(const char* what, const control::safety::Margins& m) {
  std::printf("%s: peak of statistic / threshold:", what);
  for (int i = 0; i < control::safety::Margins::kCount; ++i) {
    const auto of = static_cast<control::safety::Margins::Of>(i);
    std::printf(" %s %.2f", control::safety::Margins::name(of), m.peak[of]);
  }
  std::printf("\n");
}

}  // namespace shake::test
