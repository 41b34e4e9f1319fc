// ComediBackend's errors on the emulated boards: each names the file, line, key, device,
// subdevice and channel with comedilib's words; every mismatch of the start-up check listed;
// a failing board latches Error with valves nulled where the boards still answer, and a new
// configure() (what `reset` does) recovers, or says why not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <utility>

#include "comedi_emulator/emulated_board.hpp"
#include "config/config_text.hpp"
#include "hal/comedi_backend.hpp"

namespace shake::hal::emulated_errors_test {
namespace {

using test::Emu;

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

std::string line_tag(const std::string& needle) {
  const std::string text = test::read_text(test::emulated_rig_path());
  return test::emulated_rig_path() + ":" + std::to_string(test::line_of(text, needle));
}

class EmulatedErrors : public ::testing::Test {
 protected:
  void SetUp() override { rig = test::emulated_rig(); }
  /// Fresh boards, the backend configured and active, one good tick with every valve at
  /// `valve`.
  void run_one_tick(double valve) {
    emu.restart(false);
    ASSERT_EQ(b.configure(rig), std::nullopt);
    ASSERT_EQ(b.activate(), std::nullopt);
    out.actuators = 16;
    out.valve.fill(valve);
    ASSERT_EQ(b.read(in), IoStatus::Ok);
    ASSERT_EQ(b.write(out), IoStatus::Ok);
  }
  Emu emu;
  config::RigConfig rig;
  ComediBackend b;
  SensorFrame in;
  CommandFrame out;
};

TEST_F(EmulatedErrors, AMissingDeviceIsNamedWithItsKeyAndLine) {
  emu.restart(false, "missing=/dev/comedi1");
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, line_tag("{path: /dev/comedi1") + ": backend.comedi.devices (/dev/comedi1)");
  expect_has(*err, "cannot open /dev/comedi1: No such file or directory");
  EXPECT_EQ(b.state(), State::Unconfigured);
  // Once, not once per channel of that device.
  EXPECT_EQ(err->find("cannot open /dev/comedi1"), err->rfind("cannot open /dev/comedi1"));
}

TEST_F(EmulatedErrors, EveryMismatchOfTheStartUpCheckIsListed) {
  emu.restart(false, "board=/dev/comedi0:pci-6221");
  rig.backend.comedi.displacement_inputs[7].channel = 90;   // the board has 80
  rig.backend.comedi.pressure_inputs[2].range = 9;          // it has 4 ranges
  rig.backend.comedi.acceleration_inputs[0].subdevice = 1;  // the analogue outputs
  rig.backend.comedi.digital.estop->subdevice = 0;          // analogue inputs, not digital
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "(5 problems)");
  expect_has(*err,
             "backend.comedi.devices (/dev/comedi0): board is 'pci-6221', the config "
             "expects 'pci-6733'");
  expect_has(*err, line_tag("channel: 7, range: 0, scale: 0.0125") +
                       ": backend.comedi.displacement_inputs[7] (T1_Y2): /dev/comedi2 "
                       "subdevice 0 channel 90: the subdevice has 80 channels, no channel 90");
  expect_has(*err,
             "backend.comedi.pressure_inputs[2] (T1_Z3): /dev/comedi2 subdevice 0 "
             "channel 18: the channel has 4 ranges, no range 9");
  expect_has(*err,
             "backend.comedi.acceleration_inputs[0] (T1_Z1): /dev/comedi2 subdevice 1 "
             "channel 32: subdevice is analog output, the config needs analog input");
  expect_has(*err,
             "backend.comedi.digital.estop: /dev/comedi2 subdevice 0 channel 3: "
             "subdevice is analog input, the config needs digital input or I/O");
  EXPECT_EQ(b.state(), State::Unconfigured);
}

// The front end as the boards present it: the 6733's outputs offer only a ground reference,
// the 6225 pairs AI n with AI n+8 differentially and carries 8 lines of its 32-channel DIO
// subdevice on the connector, and no two keys may share a channel.
TEST_F(EmulatedErrors, EveryFrontEndMismatchIsListedWithItsKeyAndNothingStarts) {
  emu.restart(false);
  auto& m = rig.backend.comedi;
  m.valve_outputs[1].aref = config::ComediAref::Other;           // the 6733 offers ground
  m.pressure_inputs[0].aref = config::ComediAref::Differential;  // pairs with channel + 8
  const int partner = m.pressure_inputs[0].channel + 8;
  m.acceleration_inputs[3].channel = partner;  // ... which this one uses
  m.acceleration_inputs[3].subdevice = m.pressure_inputs[0].subdevice;
  m.valve_outputs[2].channel = m.valve_outputs[3].channel;  // two valves, one DAC
  m.valve_outputs[2].device = m.valve_outputs[3].device;
  m.valve_outputs[2].subdevice = m.valve_outputs[3].subdevice;
  m.digital.estop->channel = 8;  // not on the 6225's connector
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "backend.comedi.valve_outputs[1] (");
  expect_has(*err, "aref other: the subdevice does not offer it (it offers ground)");
  expect_has(*err, "backend.comedi.pressure_inputs[0]");
  expect_has(*err, "its differential pair takes channel " + std::to_string(partner) + ", which " +
                       test::emulated_rig_path());
  expect_has(*err, "backend.comedi.acceleration_inputs[3]");
  expect_has(*err, "is already used by");
  expect_has(*err,
             "backend.comedi.digital.estop: /dev/comedi2 subdevice 2 channel 8: the "
             "pci-6225's connector has 8 lines on this port (0-7)");
  EXPECT_EQ(b.state(), State::Unconfigured);
  EXPECT_EQ(emu.count("/dev/comedi0", 0), 0U) << "no instruction list reached a board";
}

// Two PCI-6733 with swapped minors: the driver and board names agree, the PCI slot does not.
// The start-up check refuses naming the board it found; with the slot it expects it binds.
TEST_F(EmulatedErrors, TwoIdenticalBoardsWhoseMinorsSwappedAreToldApartByPciSlot) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("shake-emu-sysfs-" + std::to_string(getpid()));
  fs::remove_all(root);
  for (const auto& [minor, slot] :
       {std::pair{"comedi0", "0000:04:00.0"}, std::pair{"comedi1", "0000:03:00.0"}}) {
    fs::create_directories(root / "sys/class/comedi" / minor);
    fs::create_symlink(std::string("../../../devices/pci0000:00/") + slot,
                       root / "sys/class/comedi" / minor / "device");
  }
  emu.restart(false);
  rig.backend.comedi.devices.at(0).pci_slot = "0000:03:00.0";  // T1's board
  rig.backend.comedi.devices.at(1).pci_slot = "0000:04:00.0";  // T2's
  b.set_sysfs_root(root.string());
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err,
             "backend.comedi.devices (/dev/comedi0): this is the board at PCI "
             "0000:04:00.0, the config expects 0000:03:00.0");
  expect_has(*err,
             "backend.comedi.devices (/dev/comedi1): this is the board at PCI "
             "0000:03:00.0, the config expects 0000:04:00.0");
  EXPECT_EQ(b.state(), State::Unconfigured);
  std::swap(rig.backend.comedi.devices.at(0).pci_slot, rig.backend.comedi.devices.at(1).pci_slot);
  EXPECT_EQ(b.configure(rig), std::nullopt) << b.last_error();
  fs::remove_all(root);
}

TEST_F(EmulatedErrors, AFailingBoardLatchesErrorNamesItAndTheOthersWriteWhatTheyAreGiven) {
  run_one_tick(0.3);
  ASSERT_NEAR(emu.volts("/dev/comedi0", 1, 0), 3.0, 1e-3);
  emu.fault("fail_ioctl=/dev/comedi2@0");
  EXPECT_EQ(b.read(in), IoStatus::Error);
  EXPECT_EQ(b.state(), State::Error);
  const std::string err = b.last_error();
  expect_has(err, "/dev/comedi2 (ni_pcimio pci-6225): comedi_do_insnlist of its 50 inputs");
  expect_has(err, "backend.comedi.displacement_inputs, backend.comedi.pressure_inputs");
  expect_has(err, "Input/output error");
  // The backend reports and decides nothing: the valves keep their last command until the
  // caller (the station, RigSessionIoError below) sends null, which the boards that still
  // answer carry out.
  EXPECT_NEAR(emu.volts("/dev/comedi0", 1, 0), 3.0, 1e-3);
  out.valve.fill(0.0);
  EXPECT_EQ(b.write(out), IoStatus::Error);  // Error reported on every call
  EXPECT_NEAR(emu.volts("/dev/comedi0", 1, 0), 0.0, 1e-3);
  EXPECT_NEAR(emu.volts("/dev/comedi1", 1, 4), 0.0, 1e-3);

  // `reset`: a new configure closes and reopens the boards, and the board answers again.
  ASSERT_EQ(b.configure(rig), std::nullopt) << b.last_error();
  EXPECT_EQ(b.state(), State::Inactive);
  EXPECT_EQ(b.read(in), IoStatus::Ok);
  EXPECT_TRUE(b.last_error().empty());
}

TEST_F(EmulatedErrors, AReconfigureOfAStillBrokenBoardRefusesWithItsMessage) {
  emu.restart(false);
  ASSERT_EQ(b.configure(rig), std::nullopt);
  emu.fault("fail_ioctl_sticky=/dev/comedi0@0");
  SensorFrame s;
  CommandFrame c;
  c.actuators = 16;
  EXPECT_EQ(b.read(s), IoStatus::Ok);
  EXPECT_EQ(b.write(c), IoStatus::Error);
  expect_has(b.last_error(),
             "/dev/comedi0 (ni_pcimio pci-6733): comedi_do_insnlist of its 8 "
             "outputs");
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "cannot open /dev/comedi0: Input/output error");
  EXPECT_EQ(b.state(), State::Unconfigured);
}

// ni_mio_common.c's ni_ai_insn_read gives up on a conversion that never reaches the FIFO with
// -ETIME: the tick's read fails with the board named and comedilib's words for it, the
// station's null still reaches the outputs, and a reconfigure (`reset`) recovers.
TEST_F(EmulatedErrors, AConversionThatTimesOutLatchesErrorNamingItAndResetRecovers) {
  run_one_tick(0.0);
  emu.fault("etime_at=/dev/comedi2@0");
  EXPECT_EQ(b.read(in), IoStatus::Error);
  EXPECT_EQ(b.state(), State::Error);
  expect_has(b.last_error(), "/dev/comedi2 (ni_pcimio pci-6225): comedi_do_insnlist of its 50 inputs");
  expect_has(b.last_error(), std::strerror(ETIME));
  out.valve.fill(0.0);
  EXPECT_EQ(b.write(out), IoStatus::Error);
  EXPECT_NEAR(emu.volts("/dev/comedi0", 1, 0), 0.0, 2e-3) << "the null reached the valves";
  ASSERT_EQ(b.configure(rig), std::nullopt) << b.last_error();
  EXPECT_EQ(b.read(in), IoStatus::Ok);
}

// A board that goes away mid-run (comedi_fops.c answers every call on a detached device with
// -ENODEV): the tick fails naming the board and "No such device", the other boards still take
// the null, and a reconfigure is refused with the same words until the board is back.
TEST_F(EmulatedErrors, ABoardUnpluggedMidRunLatchesErrorAndReconfigureSaysItIsGone) {
  run_one_tick(0.3);
  emu.fault("unplug_at=/dev/comedi0@0");
  EXPECT_EQ(b.read(in), IoStatus::Ok) << "the input board still answers";
  EXPECT_EQ(b.write(out), IoStatus::Error);
  expect_has(b.last_error(), "/dev/comedi0 (ni_pcimio pci-6733): comedi_do_insnlist of its 8 outputs");
  expect_has(b.last_error(), std::strerror(ENODEV));
  out.valve.fill(0.0);
  EXPECT_EQ(b.write(out), IoStatus::Error);
  EXPECT_NEAR(emu.volts("/dev/comedi1", 1, 0), 0.0, 2e-3) << "T2's valves took the null";
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, std::string("cannot open /dev/comedi0: ") + std::strerror(ENODEV));
  EXPECT_EQ(b.state(), State::Unconfigured);
}

TEST_F(EmulatedErrors, ReleaseLeavesTheValvesAtNull) {
  emu.restart(false);
  rig.backend.comedi.valve_outputs[1].null_v = 0.2;
  {
    ComediBackend local;
    ASSERT_EQ(local.configure(rig), std::nullopt);
    ASSERT_EQ(local.activate(), std::nullopt);
    SensorFrame s;
    CommandFrame c;
    c.actuators = 16;
    c.valve.fill(-0.6);
    local.set_supply_pressure_target(25e6);
    ASSERT_EQ(local.read(s), IoStatus::Ok);
    ASSERT_EQ(local.write(c), IoStatus::Ok);
    ASSERT_NEAR(emu.volts("/dev/comedi0", 1, 1), 0.2 - 6.0, 1e-3);
    ASSERT_EQ(emu.line("/dev/comedi2", 2, 0), 1);
  }  // destroyed while Active, as on SIGTERM's way out
  EXPECT_NEAR(emu.volts("/dev/comedi0", 1, 1), 0.2, 1e-3);
  EXPECT_NEAR(emu.volts("/dev/comedi1", 1, 3), 0.0, 1e-3);
  EXPECT_EQ(emu.line("/dev/comedi2", 2, 0), 0);
  EXPECT_EQ(emu.line("/dev/comedi2", 2, 1), 0);
}

}  // namespace
}  // namespace shake::hal::emulated_errors_test

namespace shake::hal::emulated_errors_test {
namespace {

constexpr lsampl_t kThreeVolts = 42598;  // 16 bits over +-10 V: 32768 + 3/20 * 65535

// comedi_lock (comedi_fops.c, do_lock_ioctl / parse_insn): another file's lock gives EBUSY to
// comedi_lock and EACCES to instructions. The backend locks every subdevice it uses before
// it writes anything, and is refused, writing nothing, where another program holds one.
TEST_F(EmulatedErrors, ASubdeviceAnotherProgramLockedRefusesTheConfigureAndWritesNothing) {
  emu.restart(false);
  comedi_t* other = comedi_open("/dev/comedi0");  // e.g. comedi_test, holding the valves' DAC
  ASSERT_NE(other, nullptr);
  ASSERT_EQ(comedi_data_write(other, 1, 0, 0, AREF_GROUND, kThreeVolts), 1);
  ASSERT_EQ(comedi_lock(other, 1), 0);
  const double left = emu.volts("/dev/comedi0", 1, 0);  // 3 V and this board's own error
  EXPECT_NEAR(left, 3.0, 0.05);
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "/dev/comedi0 subdevice 1: comedi_lock: ");
  expect_has(*err, "another program holds it");
  EXPECT_EQ(b.state(), State::Unconfigured);
  EXPECT_EQ(emu.volts("/dev/comedi0", 1, 0), left) << "the other program's output stays";
  comedi_close(other);
  // Once the other program let go, the same backend configures.
  EXPECT_EQ(b.configure(rig), std::nullopt);
}

TEST_F(EmulatedErrors, WhileTheBackendRunsAnotherProgramCannotLockOrWriteItsBoards) {
  emu.restart(false);
  auto running = std::make_unique<ComediBackend>();
  ASSERT_EQ(running->configure(rig), std::nullopt);
  ASSERT_EQ(running->activate(), std::nullopt);
  comedi_t* other = comedi_open("/dev/comedi0");
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(comedi_lock(other, 1), -1);
  EXPECT_EQ(comedi_errno(), EBUSY);
  EXPECT_EQ(comedi_data_write(other, 1, 0, 0, AREF_GROUND, kThreeVolts), -1);
  EXPECT_EQ(comedi_errno(), EACCES);
  EXPECT_NEAR(emu.volts("/dev/comedi0", 1, 0), 0.0, 1e-3) << "the valve stays at null";
  SensorFrame s;
  CommandFrame c;
  c.actuators = 16;
  EXPECT_EQ(running->read(s), IoStatus::Ok);
  EXPECT_EQ(running->write(c), IoStatus::Ok) << running->last_error();
  running.reset();
  EXPECT_EQ(comedi_lock(other, 1), 0) << "the backend's close released its locks";
  comedi_close(other);
}

}  // namespace
}  // namespace shake::hal::emulated_errors_test
