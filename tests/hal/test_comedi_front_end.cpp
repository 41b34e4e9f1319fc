// The front end across the map: duplicates, differential pairs by the driver's pairing,
// digital lines the connector carries; and a range that is not in volts.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "hal/comedi_front_end.hpp"
#include "hal/comedi_startup_check.hpp"

namespace shake::hal::comedi_front_end_test {
namespace {

using config::ComediAref;

ChannelUse input(const std::string& key, int channel, ComediAref aref = ComediAref::Ground) {
  return {key, "/dev/comedi2", "ni_pcimio", "pci-6225", 0, channel, true, aref};
}

ChannelUse line(const std::string& key, int channel) {
  return {key, "/dev/comedi2", "ni_pcimio", "pci-6225", 2, channel, false, ComediAref::Ground};
}

TEST(ComediFrontEnd, NiPairsAChannelWithTheOneEightAboveInEachBankOfSixteen) {
  EXPECT_EQ(differential_partner("ni_pcimio", 0), 8);
  EXPECT_EQ(differential_partner("ni_pcimio", 7), 15);
  EXPECT_EQ(differential_partner("ni_pcimio", 8), -1);
  EXPECT_EQ(differential_partner("ni_pcimio", 17), 25);
  EXPECT_EQ(differential_partner("adv_pci1710", 4), 5);
  EXPECT_EQ(differential_partner("adv_pci1710", 5), -1);
  EXPECT_FALSE(differential_partner("some_driver", 3).has_value());
}

TEST(ComediFrontEnd, AWellFormedMapHasNoFinding) {
  EXPECT_TRUE(
      check_front_end({input("a", 0, ComediAref::Differential), input("b", 1),
                       input("c", 16, ComediAref::Differential), line("estop", 3), line("pump", 0)})
          .empty());
}

TEST(ComediFrontEnd, AChannelUsedTwiceNamesBothKeys) {
  const auto p = check_front_end(
      {input("pressure_inputs[2] (T1_Z3)", 5), input("acceleration_inputs[0] (T1_Z1)", 5)});
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0],
            "acceleration_inputs[0] (T1_Z1): /dev/comedi2 subdevice 0 channel 5 is already used "
            "by pressure_inputs[2] (T1_Z3)");
}

TEST(ComediFrontEnd, ADifferentialPairsPartnerUsedElsewhereOrAPairsNegativeInputAreRefused) {
  auto p = check_front_end({input("a", 1, ComediAref::Differential), input("b", 9)});
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0],
            "a: /dev/comedi2 subdevice 0 channel 1: its differential pair takes channel 9, "
            "which b uses");
  p = check_front_end({input("a", 9, ComediAref::Differential)});
  ASSERT_EQ(p.size(), 1U);
  EXPECT_NE(p[0].find("differential on channel 9, which on ni_pcimio is the negative input"),
            std::string::npos)
      << p[0];
}

TEST(ComediFrontEnd, ALineThePci6225sConnectorDoesNotCarryIsRefused) {
  const auto p = check_front_end({line("digital.estop", 8), line("digital.pump_enable", 7)});
  ASSERT_EQ(p.size(), 1U);
  EXPECT_EQ(p[0],
            "digital.estop: /dev/comedi2 subdevice 2 channel 8: the pci-6225's connector "
            "has 8 lines on this port (0-7), though its driver (ni_pcimio) lists more "
            "channels");
}

TEST(ComediFrontEnd, AMilliampereRangeIsNamedForASignalScaledPerVolt) {
  const comedi_range ma{0.0, 20.0, UNIT_mA};
  const auto p = range_unit_problem(ma, 3);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(*p, "range 3 is 0 to 20 mA: the config's scales are per volt; choose a range in V");
  EXPECT_FALSE(range_unit_problem(comedi_range{-10.0, 10.0, UNIT_volt}, 0).has_value());
}

}  // namespace
}  // namespace shake::hal::comedi_front_end_test

namespace shake::hal::comedi_front_end_test {
namespace {

// The board behind /dev/comediN is the PCI device sysfs links to: compared with the config's
// pci_slot, on a tree made here (a real machine links ../../../0000:03:00.0).
TEST(ComediBoardIdentity, ThePciSlotIsReadFromSysfsAndAMismatchSaysWhichBoardItIs) {
  namespace fs = std::filesystem;
  const fs::path root = fs::temp_directory_path() / ("shake-sysfs-" + std::to_string(getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "sys/class/comedi/comedi0");
  fs::create_symlink("../../../devices/pci0000:00/0000:00:1c.0/0000:04:00.0",
                     root / "sys/class/comedi/comedi0/device");
  EXPECT_EQ(check_pci_slot("/dev/comedi0", "0000:04:00.0", root.string()), std::nullopt);
  const auto p = check_pci_slot("/dev/comedi0", "0000:03:00.0", root.string());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(*p,
            "this is the board at PCI 0000:04:00.0, the config expects 0000:03:00.0 (the "
            "minors changed order, or the board moved)");
  const auto none = check_pci_slot("/dev/comedi1", "0000:03:00.0", root.string());
  ASSERT_TRUE(none.has_value());
  EXPECT_NE(none->find("/sys/class/comedi/comedi1/device names no PCI device"), std::string::npos)
      << *none;
  fs::remove_all(root);
}

}  // namespace
}  // namespace shake::hal::comedi_front_end_test
