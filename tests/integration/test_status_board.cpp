// The station's status board (daemon/station/status_board.hpp): what the servo thread
// publishes is what a reader loads, field by field, the records whole; publishing allocates
// nothing.
#include <gtest/gtest.h>

#include "daemon/station/status_board.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::test::status_board_test {
namespace {

using daemon::StationStatus;
using daemon::StatusBoard;

StationStatus sample_status(std::uint64_t tick) {
  StationStatus s;
  s.tick = tick;
  s.time_s = 1e-3 * static_cast<double>(tick);
  s.servo_mode = control::servo::ServoMode::FadeOut;
  s.fault = daemon::FaultCode::LimitSync;
  s.fault_actuator = 7;
  s.supply_pressure_pa = 20.5e6;
  s.run_id = 3;
  s.run_index = 1234;
  s.max_internal_pressure_pa = 1.25e6;
  s.ticks_with_commands = 99;  // the station's own count: not published here
  s.fault_record.trip.code = daemon::FaultCode::LimitSync;
  s.fault_record.trip.value = 0.016;
  s.fault_record.tick = tick - 10;
  s.fault_record.null_tick = -1;
  s.last_warning.trip.code = daemon::FaultCode::LimitVelocity;
  s.warnings = 4;
  s.supply_stage = daemon::SupplyStage::High;
  s.margins.peak[control::safety::Margins::Sync] = 0.93;
  s.open_loop.serial = 2;
  s.open_loop.outcome = daemon::OpenLoopRecord::Outcome::Stopped;
  s.open_loop.pressure_end_pa = -3.5e6;
  return s;
}

TEST(StatusBoard, ReadsBackWhatWasPublished) {
  StatusBoard board;
  const StationStatus before = board.load();
  EXPECT_EQ(before.fault_actuator, -1) << "a default status before the first publish";
  EXPECT_EQ(before.fault_record.null_tick, -1);
  EXPECT_EQ(before.fault_record.trip.actuator, -1);
  EXPECT_EQ(before.open_loop.actuator, -1);

  const StationStatus s = sample_status(5000);
  board.publish(s);
  const StationStatus l = board.load();
  EXPECT_EQ(l.tick, s.tick);
  EXPECT_EQ(l.time_s, s.time_s);
  EXPECT_EQ(l.servo_mode, s.servo_mode);
  EXPECT_EQ(l.fault, s.fault);
  EXPECT_EQ(l.fault_actuator, s.fault_actuator);
  EXPECT_EQ(l.supply_pressure_pa, s.supply_pressure_pa);
  EXPECT_EQ(l.run_id, s.run_id);
  EXPECT_EQ(l.run_index, s.run_index);
  EXPECT_EQ(l.max_internal_pressure_pa, s.max_internal_pressure_pa);
  EXPECT_EQ(l.ticks_with_commands, 0u) << "the station's to fill in";
  EXPECT_EQ(l.fault_record.trip.code, s.fault_record.trip.code);
  EXPECT_EQ(l.fault_record.trip.value, s.fault_record.trip.value);
  EXPECT_EQ(l.fault_record.tick, s.fault_record.tick);
  EXPECT_EQ(l.last_warning.trip.code, s.last_warning.trip.code);
  EXPECT_EQ(l.warnings, s.warnings);
  EXPECT_EQ(l.supply_stage, s.supply_stage);
  EXPECT_EQ(l.margins.peak, s.margins.peak);
  EXPECT_EQ(l.open_loop.serial, s.open_loop.serial);
  EXPECT_EQ(l.open_loop.outcome, s.open_loop.outcome);
  EXPECT_EQ(l.open_loop.pressure_end_pa, s.open_loop.pressure_end_pa);
}

TEST(StatusBoard, PublishingAndLoadingAllocateNothing) {
  StatusBoard board;
  StationStatus s = sample_status(1);
  std::uint64_t seen = 0;
  {
    NoAllocGuard guard("10000 publishes and loads of the status");
    for (std::uint64_t t = 1; t <= 10000; ++t) {
      s.tick = t;
      s.open_loop.end_tick = t;
      board.publish(s);
      const StationStatus l = board.load();
      if (l.tick == t && l.open_loop.end_tick == t) ++seen;
    }
  }
  EXPECT_EQ(seen, 10000u);
}

}  // namespace
}  // namespace shake::test::status_board_test
