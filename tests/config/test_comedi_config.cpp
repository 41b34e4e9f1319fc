// backend.comedi's per-channel keys: read as written, and each bad value named with its line.
#include <gtest/gtest.h>

#include "config/config_text.hpp"
#include "config/load.hpp"

namespace shake::config::comedi_config_test {
namespace {

using shake::test::errors_of;
using shake::test::expect_error;
using shake::test::line_of;
using shake::test::read_text;
using shake::test::replace_once;
using shake::test::shipped_config_path;

const std::string& kName = shake::test::kRigFileName;

std::string comedi_text() {
  return read_text(shipped_config_path("comedi-example.yaml"));
}

TEST(ComediConfig, ShippedMapCarriesDevicesDigitalLinesAndLineNumbers) {
  const std::string text = comedi_text();
  const auto parsed = parse_rig_config(text, kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  const ComediBackendConfig& c = parsed.rig->backend.comedi;
  ASSERT_EQ(c.devices.size(), 3u);
  EXPECT_EQ(c.devices[2].board, "pci-6225");
  ASSERT_TRUE(c.digital.estop.has_value());
  EXPECT_TRUE(c.digital.estop->active_low);  // the default of a wired e-stop
  ASSERT_TRUE(c.digital.pump_enable.has_value());
  EXPECT_FALSE(c.digital.pump_enable->active_low);
  EXPECT_EQ(c.displacement_inputs[3].line, line_of(text, "channel: 3, range: 0, scale: 0.0125"));
  EXPECT_EQ(c.valve_outputs[0].aref, ComediAref::Ground);
  EXPECT_EQ(c.valve_outputs[0].polarity, 1.0);
}

TEST(ComediConfig, ArefPolarityAndNullVoltageAreRead) {
  const std::string text =
      replace_once(comedi_text(), "comedi0, subdevice: 1, channel: 0, range: 0, scale: 10.0}",
                   "comedi0, subdevice: 1, channel: 0, range: 0, scale: 10.0, polarity: "
                   "inverted, null_v: 0.12, aref: differential}");
  const auto parsed = parse_rig_config(text, kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  const ComediChannel& v = parsed.rig->backend.comedi.valve_outputs[0];
  EXPECT_EQ(v.polarity, -1.0);
  EXPECT_EQ(v.null_v, 0.12);
  EXPECT_EQ(v.aref, ComediAref::Differential);
}

TEST(ComediConfig, UnknownArefIsNamedWithItsLine) {
  const std::string text = replace_once(comedi_text(), "channel: 5, range: 0, scale: 0.0125}",
                                        "channel: 5, range: 0, scale: 0.0125, aref: diff}");
  expect_error(errors_of(text), "backend.comedi.displacement_inputs[5].aref",
               line_of(text, "aref: diff"), "'diff' is not one of");
}

TEST(ComediConfig, AnInputHasNoNullVoltage) {
  const std::string text = replace_once(comedi_text(), "channel: 16, range: 0, scale: 3000000.0}",
                                        "channel: 16, range: 0, scale: 3000000.0, null_v: 0.1}");
  expect_error(errors_of(text), "backend.comedi.pressure_inputs[0].null_v",
               line_of(text, "null_v: 0.1"), "unknown key");
}

TEST(ComediConfig, AZeroScaleIsRefused) {
  const std::string text = replace_once(comedi_text(), "channel: 32, range: 0, scale: 0.5}",
                                        "channel: 32, range: 0, scale: 0.0}");
  expect_error(errors_of(text), "backend.comedi.acceleration_inputs[0].scale",
               line_of(text, "channel: 32, range: 0, scale: 0.0}"), "must not be 0");
}

TEST(ComediConfig, BadPolarityIsNamed) {
  const std::string text =
      replace_once(comedi_text(), "comedi0, subdevice: 1, channel: 5, range: 0, scale: 10.0}",
                   "comedi0, subdevice: 1, channel: 5, range: 0, scale: 10.0, polarity: reverse}");
  expect_error(errors_of(text), "backend.comedi.valve_outputs[5].polarity",
               line_of(text, "polarity: reverse"), "'reverse' is not one of: normal, inverted");
}

// The example rig is DAQ-paced (a real driver's software-timed reads are slow and skewed);
// a file without the key is software-paced, and the conversion interval defaults to 0.
TEST(ComediConfig, TheExampleIsDaqPacedAndAFileWithoutTheKeyIsSoftwarePaced) {
  const auto shipped = parse_rig_config(comedi_text(), kName);
  ASSERT_TRUE(shipped.ok()) << join(shipped.errors);
  EXPECT_EQ(shipped.rig->backend.comedi.pacing, ComediPacing::Daq);
  EXPECT_EQ(shipped.rig->backend.comedi.pacing_line, line_of(comedi_text(), "pacing: daq"));
  EXPECT_EQ(shipped.rig->backend.comedi.convert_interval_ns, 0);
  std::string text = replace_once(comedi_text(), "    pacing: daq ", "    # no pacing key ");
  text = replace_once(text, "    convert_interval_ns: 0 ", "    # convert_interval_ns: 0 ");
  const auto parsed = parse_rig_config(text, kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  EXPECT_EQ(parsed.rig->backend.comedi.pacing, ComediPacing::Software);
  text = replace_once(comedi_text(), "convert_interval_ns: 0 ", "convert_interval_ns: -5 ");
  expect_error(errors_of(text), "backend.comedi.convert_interval_ns",
               line_of(text, "convert_interval_ns: -5"), "");
}

TEST(ComediConfig, UnknownPacingIsNamedWithItsLine) {
  const std::string text = replace_once(comedi_text(), "pacing: daq", "pacing: hardware");
  expect_error(errors_of(text), "backend.comedi.pacing", line_of(text, "pacing: hardware"),
               "'hardware' is not one of: software, daq");
}

}  // namespace
}  // namespace shake::config::comedi_config_test

namespace shake::config::comedi_config_test {
namespace {

// A real rig's controller that cannot see the e-stop chain would drive on through a pressed
// button or a cut wire: the Comedi backend needs the line, and its absence is named.
TEST(ComediConfig, AComediRigWithoutTheEStopLineIsRefusedNamingTheKey) {
  const std::string estop =
      "      estop: {device: /dev/comedi2, subdevice: 2, channel: 3, active_low: true}   # wired "
      "NC chain\n";
  const std::string text = replace_once(comedi_text(), estop, "");
  expect_error(errors_of(text), "backend.comedi.digital.estop",
               line_of(text, "pump_enable: {device: /dev/comedi2"), "missing required key");
}

TEST(ComediConfig, AComediRigWithoutDigitalLinesIsRefusedNamingTheKey) {
  std::string text = comedi_text();
  const auto from = text.find("    digital:");
  const auto to = text.find("\nservo:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  text.erase(from, to + 1 - from);
  const auto errors = errors_of(text);
  bool named = false;
  for (const auto& e : errors) named = named || e.key == "backend.comedi.digital";
  EXPECT_TRUE(named) << join(errors);
}

}  // namespace
}  // namespace shake::config::comedi_config_test

namespace shake::config::comedi_config_test {
namespace {

// Identical boards are bound by PCI slot: the address is kept, and one that is not a PCI
// address is refused naming the key and its line.
TEST(ComediConfig, APciSlotIsAPciAddressOrRefusedNamingItsLine) {
  const std::string shipped = "pci_slot: \"0000:03:00.0\"";
  const auto parsed = parse_rig_config(comedi_text(), kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  EXPECT_EQ(parsed.rig->backend.comedi.devices.at(0).pci_slot, "0000:03:00.0");
  const std::string text = replace_once(comedi_text(), shipped, "pci_slot: 3:0.0");
  expect_error(errors_of(text), "backend.comedi.devices[0].pci_slot",
               line_of(text, "pci_slot: 3:0.0"), "'3:0.0' is not a PCI address");
}

// Each board's calibration file: kept as written when absolute, found beside the rig file when
// relative, `none` kept, an empty one refused naming the key and its line (by the reader:
// every string key is non-empty).
TEST(ComediConfig, ACalibrationIsAFileBesideTheRigOrNone) {
  const std::string shipped = "calibration: /var/lib/shaketable/calibration/pci-6733-0000:03:00.0.cal";
  std::string text = comedi_text();
  auto parsed = parse_rig_config(text, kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  const auto& devices = parsed.rig->backend.comedi.devices;
  EXPECT_EQ(devices.at(0).calibration, "/var/lib/shaketable/calibration/pci-6733-0000:03:00.0.cal");
  EXPECT_EQ(devices.at(0).calibration_line, line_of(text, shipped));
  EXPECT_EQ(devices.at(2).calibration, "/var/lib/shaketable/calibration/pci-6225-0000:05:00.0.cal");

  text = replace_once(comedi_text(), shipped, "calibration: boards/t1.cal");
  parsed = parse_rig_config(text, "/etc/shaketable/rig.yaml");
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  EXPECT_EQ(parsed.rig->backend.comedi.devices.at(0).calibration, "/etc/shaketable/boards/t1.cal");

  text = replace_once(comedi_text(), shipped, "calibration: none");
  parsed = parse_rig_config(text, "/etc/shaketable/rig.yaml");
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
  EXPECT_EQ(parsed.rig->backend.comedi.devices.at(0).calibration, "none");

  text = replace_once(comedi_text(), shipped, "calibration: \"\"");
  expect_error(errors_of(text), "backend.comedi.devices[0].calibration",
               line_of(text, "calibration: \"\""), "expected a non-empty string");
}

}  // namespace
}  // namespace shake::config::comedi_config_test
