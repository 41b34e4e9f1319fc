// The rig session on DAQ-paced emulated boards, on the real clock (the board's `wall` scan
// clock paces the servo thread): a scan clock that stops latches `io_error` naming the device
// with the valves at null, and `reset` recovers with a new acquisition.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <thread>

#include "comedi_emulator/emulated_board.hpp"
#include "daemon/station/rig_session.hpp"

namespace shake::daemon::emulated_daq_session_test {
namespace {

constexpr const char* kAi = "/dev/comedi2";

template <class F>
bool wait_for(F done, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

TEST(EmulatedDaqSessionRealClock, AStalledScanClockLatchesIoErrorWithValvesAtNullAndResetRecovers) {
  setenv("SHAKE_EMU_SCAN_CLOCK", "wall", 1);
  test::Emu emu;
  emu.restart(true);
  auto rig = test::emulated_rig();
  rig.backend.comedi.pacing = config::ComediPacing::Daq;
  // 100 Hz: the watchdog's 2 periods are 20 ms, above the pauses of a shared VM that stop the
  // emulated board's clock thread whatever its priority (a real board's DMA does not pause).
  // At 500 Hz (4 ms) one such pause latched a second io_error after the reset, on a machine
  // otherwise idle. The rule checked is the same at any rate: 2 periods without a scan.
  rig.fs_hz = 100;
  {
    RigSession session(rig, /*virtual_time=*/false);
    ASSERT_TRUE(session.start().ok());
    ASSERT_TRUE(wait_for([&] { return session.progress_ticks() > 100; }, 5.0));
    EXPECT_EQ(session.status().fault, FaultCode::None)
        << session.backend_error() << " ticks " << session.progress_ticks() << " scans "
        << emu.count(kAi, 4) << " missed " << session.latency().missed << " max wake us "
        << session.latency().wakeup.max_ns / 1000;
    // The board paces: the loop's ticks are its scans (the first wait skipped those made
    // before the loop started).
    const unsigned long scans = emu.count(kAi, 4);
    const std::string stall = "scan_stall_at=/dev/comedi2@" + std::to_string(scans + 50);
    emu.fault(stall.c_str());
    ASSERT_TRUE(wait_for([&] { return session.status().fault != FaultCode::None; }, 5.0));
    EXPECT_EQ(session.status().fault, FaultCode::Io);
    const std::string err = session.backend_error();
    EXPECT_NE(err.find("/dev/comedi2 (pacing: daq, subdevice 0, 49 channels every 10000000 ns)"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("no scan within 2 periods"), std::string::npos) << err;
    for (unsigned ch = 0; ch < 8; ++ch) {
      EXPECT_NEAR(emu.volts("/dev/comedi0", 1, ch), rig.backend.comedi.valve_outputs[ch].null_v,
                  1e-3);
    }
    const unsigned long commands = emu.count(kAi, 5);
    EXPECT_EQ(session.reset(), std::nullopt);
    ASSERT_TRUE(wait_for([&] { return session.status().fault == FaultCode::None; }, 5.0));
    const std::uint64_t ticks = session.progress_ticks();
    ASSERT_TRUE(wait_for([&] { return session.progress_ticks() > ticks + 100; }, 5.0));
    EXPECT_EQ(session.status().fault, FaultCode::None) << session.backend_error();
    EXPECT_GT(emu.count(kAi, 5), commands) << "the reset started a new acquisition";
  }
  unsetenv("SHAKE_EMU_SCAN_CLOCK");
}

}  // namespace
}  // namespace shake::daemon::emulated_daq_session_test
