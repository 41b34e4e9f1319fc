// Helpers of the safety-monitor tests: the station's safety status in words.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "daemon/station/fault_report.hpp"
#include "daemon/station/rig_session.hpp"
#include "earthquake_drive.hpp"

namespace shake::test {

/// "sensor_implausible at T1_X1 (displacement, kinematic): 4.75 mm against 2 mm, abort; ..."
inline std::string describe(const config::RigConfig& rig, const daemon::FaultRecord& f) {
  return daemon::describe_fault(f, rig);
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
