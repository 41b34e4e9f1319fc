// One policy owner for an I/O failure: the backend reports it (Error, the device, errno) and
// the station decides. Mid-run a board's instruction lists fail: the station latches
// io_error, ends the run, cuts the supply and puts the valves at null, which every board that
// still answers carries out (the failed one cannot be written). The HAL's own part, that it
// decides nothing, is in test_emulated_errors.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "comedi_emulator/emulated_board.hpp"
#include "daemon/jobs/table_player.hpp"
#include "daemon/station/rig_session.hpp"
#include "hal/comedi_emulation.hpp"

namespace shake::daemon::emulated_io_policy_test {
namespace {

constexpr const char* kAi = "/dev/comedi2";  // inputs, and the pump and solenoid lines

class RigSessionIoError : public ::testing::Test {
 protected:
  void SetUp() override {
    emu.restart(true);
    ASSERT_TRUE(hal::comedi_boards_emulated());
    session = std::make_unique<RigSession>(rig, /*virtual_time=*/true);
    ASSERT_TRUE(session->start().ok());
    ASSERT_EQ(session->hydraulics_on(session->ticket()).result, HydraulicsOn::Result::Reached);
    ASSERT_EQ(emu.line(kAi, 2, 0), 1) << "pump enable";
    ASSERT_EQ(emu.line(kAi, 2, 1), 1) << "high-pressure solenoid";
  }
  void TearDown() override { session->shutdown(); }

  /// A 4 s sine on X1 with `fault` injected just before; the run's result.
  PlayResult play_into(const std::string& fault) {
    const auto n = static_cast<Eigen::Index>(4.0 * rig.fs_hz);
    Eigen::MatrixXd drive =
        Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(rig.channels.size()));
    for (Eigen::Index i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rig.fs_hz;
      drive(i, 0) = 0.01 * std::pow(std::sin(std::numbers::pi * t / 4.0), 2) *
                    std::sin(2 * std::numbers::pi * 2.0 * t);
    }
    emu.fault(fault.c_str());
    SessionPlayer player(*session, session->ticket());
    PlayResult r = player.play(RunKind::Play, drive, [](double) {});
    EXPECT_EQ(r.outcome, RunOutcome::Faulted);
    EXPECT_LT(r.samples_played, n);
    const StationStatus s = session->status();
    EXPECT_EQ(s.fault, FaultCode::Io);
    EXPECT_EQ(s.fault_record.trip.action, config::TripAction::HydraulicsOff);
    return r;
  }
  /// Every valve output on `device` at its null voltage.
  void expect_valves_at_null_on(const std::string& device) {
    int checked = 0;
    for (std::size_t i = 0; i < rig.backend.comedi.valve_outputs.size(); ++i) {
      const auto& o = rig.backend.comedi.valve_outputs[i];
      if (o.device != device) continue;
      EXPECT_NEAR(emu.volts(o.device.c_str(), static_cast<unsigned>(o.subdevice),
                            static_cast<unsigned>(o.channel)),
                  o.null_v, 1e-3)
          << "valve " << i << " on " << o.device;
      ++checked;
    }
    EXPECT_GT(checked, 0) << device;
  }

  test::Emu emu;
  config::RigConfig rig = test::emulated_rig();
  std::unique_ptr<RigSession> session;
};

TEST_F(RigSessionIoError, TheInputBoardFailsAndTheStationNullsEveryValve) {
  play_into("fail_ioctl=/dev/comedi2@1500");
  EXPECT_NE(session->backend_error().find("/dev/comedi2"), std::string::npos)
      << session->backend_error();
  expect_valves_at_null_on("/dev/comedi0");
  expect_valves_at_null_on("/dev/comedi1");
  // Its pump and solenoid lines are on the failed board: they keep their level, and the
  // watchdog relay (heartbeat, also on that board) is what drops the pump then.
}

TEST_F(RigSessionIoError, AValveBoardFailsAndTheStationCutsThePumpOnTheBoardThatAnswers) {
  play_into("fail_ioctl=/dev/comedi0@1500");
  EXPECT_NE(session->backend_error().find("/dev/comedi0"), std::string::npos)
      << session->backend_error();
  expect_valves_at_null_on("/dev/comedi1");
  EXPECT_EQ(emu.line(kAi, 2, 0), 0) << "the pump's enable is off";
  EXPECT_EQ(emu.line(kAi, 2, 1), 0) << "the solenoid is off";
}

}  // namespace
}  // namespace shake::daemon::emulated_io_policy_test
