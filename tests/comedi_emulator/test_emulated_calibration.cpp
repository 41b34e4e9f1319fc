// Each board's calibration on the emulated boards, as comedilib and ni_pcimio do it: the
// PCI-6733's outputs are off by their own gain and offset until configure writes its file's
// caldac values (comedi_apply_parsed_calibration), the PCI-6225 converts through its file's
// polynomials, a board that needs a file and has none is refused unless the config says
// `calibration: none`, and the files are read by comedilib's own parser.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "comedi_emulator/emulated_board.hpp"
#include "hal/comedi_backend.hpp"

namespace shake::hal::emulated_calibration_test {
namespace {

using test::Emu;

constexpr double kLsb = 20.0 / 65535;  // +-10 V, 16 bits
// A PCI-6733 output once its caldacs hold its calibration: within half a caldac step of its
// offset (0.5 mV) and of its gain (1e-4: 1 mV at 10 V), and one DAC step.
constexpr double kCalibratedV = kLsb + 0.5e-3 + 1e-3;

std::string shipped_file(int device) {
  return std::string(SHAKE_SOURCE_DIR) + "/config/calibration/emulated-comedi" +
         std::to_string(device) + ".cal";
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void expect_has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

class EmulatedCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    emu.restart(false);
    rig = test::emulated_rig();
    dir = std::filesystem::temp_directory_path() /
          ("shake-calibration-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  std::string& calibration(int device) {
    return rig.backend.comedi.devices.at(static_cast<std::size_t>(device)).calibration;
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  }
  /// Every valve at `command` of full opening, one tick; the worst pin error against the
  /// volts asked for, over both PCI-6733.
  double worst_valve_error(double command) {
    k.c.actuators = 16;
    k.c.valve.fill(command);
    EXPECT_EQ(b.read(k.s), IoStatus::Ok) << b.last_error();
    EXPECT_EQ(b.write(k.c), IoStatus::Ok) << b.last_error();
    double worst = 0;
    for (const auto& o : rig.backend.comedi.valve_outputs) {
      const double pin = emu.volts(o.device.c_str(), static_cast<unsigned>(o.subdevice),
                                   static_cast<unsigned>(o.channel));
      worst = std::max(worst, std::abs(pin - o.scale * command));
    }
    return worst;
  }

  Emu emu;
  config::RigConfig rig;
  ComediBackend b;
  struct {
    SensorFrame s;
    CommandFrame c;
  } k;
  std::filesystem::path dir;
};

// The shipped files of the emulated rig are what the emulated comedi_calibrate and
// comedi_soft_calibrate write for these boards, and comedilib's own parser reads them.
TEST_F(EmulatedCalibration, TheShippedFilesAreWhatTheEmulatedCalibratorsWriteAndComedilibReads) {
  for (int device = 0; device < 3; ++device) {
    const std::string fresh = (dir / ("comedi" + std::to_string(device))).string();
    ASSERT_EQ(emu.save_calibration(("/dev/comedi" + std::to_string(device)).c_str(), fresh.c_str()),
              0);
    EXPECT_EQ(read_file(fresh), read_file(shipped_file(device))) << shipped_file(device);
    comedi_calibration_t* parsed = comedi_parse_calibration_file(shipped_file(device).c_str());
    ASSERT_NE(parsed, nullptr) << shipped_file(device);
    EXPECT_STREQ(parsed->driver_name, "ni_pcimio");
    EXPECT_STREQ(parsed->board_name, device < 2 ? "pci-6733" : "pci-6225");
    // PCI-6733: one setting per output (two caldacs each); PCI-6225: one per range of its
    // input (4) and output (1) subdevices.
    EXPECT_EQ(parsed->num_settings, device < 2 ? 8u : 5u);
    if (device < 2) EXPECT_EQ(parsed->settings[3].num_caldacs, 2u);
    comedi_cleanup_calibration(parsed);
  }
}

TEST_F(EmulatedCalibration, TheValveOutputsAreOffUntilTheirCaldacsHoldTheBoardsCalibration) {
  calibration(0) = "none";
  calibration(1) = "none";
  ASSERT_EQ(b.configure(rig), std::nullopt);
  ASSERT_EQ(b.activate(), std::nullopt);
  // ni_mio_common.c sets the caldacs to mid-scale at attach: each output's own error stays.
  EXPECT_GT(worst_valve_error(1.0), 0.03);
  EXPECT_GT(worst_valve_error(0.0), 0.01);
  ASSERT_EQ(b.deactivate(), std::nullopt);
  rig = test::emulated_rig();  // the shipped files; configure again from Inactive
  ASSERT_EQ(b.configure(rig), std::nullopt);
  ASSERT_EQ(b.activate(), std::nullopt);
  for (const double command : {-1.0, -0.3, 0.0, 0.5, 1.0}) {
    EXPECT_LT(worst_valve_error(command), kCalibratedV) << "command " << command;
  }
  for (const auto& ch : b.channels()) {
    if (ch.output && ch.device != "/dev/comedi2") EXPECT_EQ(ch.cal, CalSource::Caldacs);
  }
}

TEST_F(EmulatedCalibration, ABoardsFileOnItsTwinLeavesTheTwinsOutputsOff) {
  // Two PCI-6733: the same driver and board names, each its own errors. A file follows the
  // board (its entry, bound by pci_slot), never the minor number that may change at boot.
  std::swap(calibration(0), calibration(1));
  ASSERT_EQ(b.configure(rig), std::nullopt) << "the names match: comedilib accepts it";
  ASSERT_EQ(b.activate(), std::nullopt);
  EXPECT_GT(std::max(worst_valve_error(-1.0), worst_valve_error(1.0)), 5 * kCalibratedV);
}

TEST_F(EmulatedCalibration, ABoardThatNeedsAFileAndHasNoneIsRefusedNamingTheKeyAndTheFix) {
  calibration(0).clear();
  calibration(2).clear();
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "backend.comedi.devices[0].calibration (/dev/comedi0): calibration: not given, "
                   "and this pci-6733 (ni_pcimio) has calibration DACs (subdevice 5)");
  expect_has(*err, "comedi_calibrate --save-file FILE -f /dev/comedi0");
  expect_has(*err, "backend.comedi.devices[2].calibration (/dev/comedi2): calibration: not given, "
                   "and this pci-6225 (ni_pcimio) is soft-calibrated (subdevice 0, 1)");
  expect_has(*err, "comedi_soft_calibrate --save-file FILE -f /dev/comedi2");
  expect_has(*err, "or calibration: none to run it uncalibrated");
  EXPECT_EQ(err->find("devices[1]"), std::string::npos) << *err;
  EXPECT_EQ(b.state(), State::Unconfigured);
  EXPECT_EQ(emu.volts("/dev/comedi0", 1, 0), 0.0) << "nothing written";
}

TEST_F(EmulatedCalibration, AMissingAForeignOrAMalformedFileIsNamed) {
  calibration(0) = (dir / "absent.cal").string();
  calibration(1) = shipped_file(2);  // the PCI-6225's
  calibration(2) = write("garbage.cal", "{ driver_name => ni_pcimio\n");
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "devices[0].calibration (/dev/comedi0): calibration " +
                       (dir / "absent.cal").string() + ": No such file or directory");
  expect_has(*err, "devices[1].calibration (/dev/comedi1): calibration " + shipped_file(2) +
                       " was made for a pci-6225 (ni_pcimio), this device is a pci-6733 "
                       "(ni_pcimio)");
  expect_has(*err, "devices[2].calibration (/dev/comedi2): calibration " +
                       (dir / "garbage.cal").string() + ": not a Comedi calibration file");
}

TEST_F(EmulatedCalibration, AChannelTheFileDoesNotCoverIsNamed) {
  // A PCI-6733 file that calibrated outputs 0-6 only, and a PCI-6225 file with the input's
  // +-10 V range alone while a pressure input is on +-5 V.
  std::string t1 = read_file(shipped_file(0));
  t1.erase(t1.find("\t\t{\n\t\t\tsubdevice => 1,\n\t\t\tchannels => [ 7, ]"));
  t1 += "\t],\n}\n";
  calibration(0) = write("t1.cal", t1);
  std::string ai = read_file(shipped_file(2));
  const auto from = ai.find("\t\t{\n\t\t\tsubdevice => 0,\n\t\t\tchannels => [ ],\n\t\t\tranges => [ 1, ]");
  const auto to = ai.find("\t\t{\n\t\t\tsubdevice => 1,");
  ai.erase(from, to - from);
  calibration(2) = write("ai.cal", ai);
  rig.backend.comedi.pressure_inputs[4].range = 1;
  const auto err = b.configure(rig);
  ASSERT_TRUE(err.has_value());
  expect_has(*err, "valve_outputs[7] (T1_Y2): /dev/comedi0 subdevice 1 channel 7 range 0: "
                   "calibration " + (dir / "t1.cal").string() +
                   " has no setting for subdevice 1 channel 7 range 0");
  expect_has(*err, "pressure_inputs[4] (T1_X1): /dev/comedi2 subdevice 0 channel 20 range 1: "
                   "calibration " + (dir / "ai.cal").string() +
                   " has no soft calibration to physical units for this channel and range");
}

TEST_F(EmulatedCalibration, TheCaldacsAreHeldAgainstAnotherProgramWhileTheRigRuns) {
  ASSERT_EQ(b.configure(rig), std::nullopt);
  comedi_t* other = comedi_open("/dev/comedi0");  // e.g. comedi_calibrate, started by mistake
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(comedi_data_write(other, 5, 0, 0, 0, 127), -1);
  EXPECT_EQ(comedi_errno(), EACCES);
  comedi_close(other);
}

TEST_F(EmulatedCalibration, TheProbeWritesNoCaldac) {
  ComediBackend probe(true);
  ASSERT_EQ(probe.configure(rig), std::nullopt);  // the boards fresh: caldacs at mid-scale
  comedi_t* look = comedi_open("/dev/comedi0");
  ASSERT_NE(look, nullptr);
  lsampl_t code = 0;
  ASSERT_EQ(comedi_data_read(look, 5, 0, 0, 0, &code), 1);
  EXPECT_EQ(code, 127u) << "the probe left the caldacs as they were";
  comedi_close(look);
  for (const auto& ch : probe.channels()) {
    if (ch.device == "/dev/comedi0") EXPECT_EQ(ch.cal, CalSource::Caldacs) << "named, not written";
  }
}

}  // namespace
}  // namespace shake::hal::emulated_calibration_test
