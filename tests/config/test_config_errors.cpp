// Broken configurations: every message names the file, the line and the key path.
#include <gtest/gtest.h>

#include <filesystem>

#include "config/config_text.hpp"
#include "config/did_you_mean.hpp"
#include "config/load.hpp"

namespace shake::config::config_errors_test {
namespace {

using shake::test::errors_of;
using shake::test::expect_error;
using shake::test::line_of;
using shake::test::read_text;
using shake::test::replace_once;
using shake::test::shipped_config_path;

const std::string& kName = shake::test::kRigFileName;

std::string sim_text() {
  return read_text(shipped_config_path("sim.yaml"));
}

TEST(ConfigErrors, TypoKeySuggestsTheRightOne) {
  const std::string text = replace_once(sim_text(), "\ntables:\n", "\ntabels:\n");
  const auto errors = errors_of(text);
  expect_error(errors, "tabels", line_of(text, "tabels:"), "did you mean 'tables'?");
  expect_error(errors, "tables", line_of(text, "rig:"), "missing required key");
}

TEST(ConfigErrors, NestedTypoCarriesTheFullPath) {
  const std::string text =
      replace_once(sim_text(), "  - name: T2\n", "  - name: T2\n    orgin_m: [0, 0, 0]\n");
  const auto errors = errors_of(text);
  expect_error(errors, "tables[1].orgin_m", line_of(text, "orgin_m"), "did you mean 'origin_m'?");
}

TEST(ConfigErrors, WrongType) {
  const std::string text =
      replace_once(sim_text(), "supply_pressure_pa: 25.0e6", "supply_pressure_pa: high");
  expect_error(errors_of(text), "hydraulics.supply_pressure_pa", line_of(text, "high"),
               "expected a number, got 'high'");
}

TEST(ConfigErrors, OutOfRangePerActuatorStroke) {
  const std::string from =
      "{name: T2_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 0.25}";
  const std::string text = replace_once(
      sim_text(), from,
      "{name: T2_X1, position_m: [-1.5, 1.0, 0.0], direction: [1, 0, 0], stroke_m: 5}");
  expect_error(errors_of(text), "tables[1].actuators[4].stroke_m", line_of(text, "stroke_m: 5}"),
               "must be in (0, 2], got 5");
}

TEST(ConfigErrors, TableBearingsNeedOneEntryPerTable) {
  const std::string sliding =
      "    - {stiffness_npm: [1.0e6, 1.0e6, 1.0e8], damping_nspm: [1.0e4, 1.0e4, 1.0e5]}  # "
      "sliding\n";
  const std::string text = replace_once(sim_text(), sliding, "");
  // Reported at the list itself, the line after its key.
  expect_error(errors_of(text), "specimen.table_bearings", line_of(text, "table_bearings:") + 1,
               "has 1 entries; give one per table (2)");
}

TEST(ConfigErrors, WithoutTableBearingsTheCommonSetIsRequired) {
  std::string text = sim_text();
  const auto from = text.find("  table_bearings:");
  const auto to = text.find("\nsensors:");
  text.replace(from, to - from, "");
  const auto errors = errors_of(text);
  // A missing key is reported where its mapping starts (its first key).
  expect_error(errors, "specimen.bearing_stiffness_npm", line_of(text, "specimen:") + 1,
               "missing required key");
}

TEST(ConfigErrors, OutOfRangeRateAndPriority) {
  std::string text = replace_once(sim_text(), "fs_hz: 1000 ", "fs_hz: 5 ");
  text = replace_once(text, "priority: 80 ", "priority: 20 ");
  const auto errors = errors_of(text);
  expect_error(errors, "rig.fs_hz", line_of(text, "fs_hz: 5"), "must be in [100, 20000]");
  expect_error(errors, "realtime.priority", line_of(text, "priority: 20"), "[51, 98]");
}

TEST(ConfigErrors, FrictionCompensationOutOfRange) {
  const std::string text =
      replace_once(sim_text(), "  velocity_filter_hz: 200\n",
                   "  velocity_filter_hz: 200\n  friction_compensation: {coulomb_n: -5, "
                   "smoothing_mps: 0}\n");
  const auto errors = errors_of(text);
  const int line = line_of(text, "friction_compensation:");
  expect_error(errors, "servo.friction_compensation.coulomb_n", line, "must be in");
  expect_error(errors, "servo.friction_compensation.smoothing_mps", line, "must be in");
}

TEST(ConfigErrors, PlantScaleOutOfRangeNamesItsKey) {
  const std::string text =
      replace_once(sim_text(), "    seed: 1\n",
                   "    seed: 1\n    plant_scale: {friction: -1, bulk_modulus: 0, "
                   "accelerometer_gain: 3}\n");
  const auto errors = errors_of(text);
  const int line = line_of(text, "plant_scale:");
  expect_error(errors, "backend.sim.plant_scale.friction", line, "must be in [0, 10]");
  expect_error(errors, "backend.sim.plant_scale.bulk_modulus", line, "must be in");
  expect_error(errors, "backend.sim.plant_scale.accelerometer_gain", line, "[0.5, 2]");
}

TEST(ConfigErrors, ValveBandwidthToleranceOutOfRangeNamesItsKey) {
  const std::string text =
      replace_once(sim_text(), "    flow_gain_tolerance: 0.1\n",
                   "    flow_gain_tolerance: 0.1\n    valve_bandwidth_tolerance: 0.95\n");
  expect_error(errors_of(text), "safety.plausibility.valve_bandwidth_tolerance",
               line_of(text, "valve_bandwidth_tolerance:"), "must be in [0, 0.9]");
}

TEST(ConfigErrors, DuplicateChannelName) {
  const std::string text =
      replace_once(sim_text(), "{name: Y2, table: 1, dof: y}", "{name: X2, table: 1, dof: y}");
  expect_error(errors_of(text), "channels[4].name", line_of(text, "{name: X2, table: 1, dof: y}"),
               "duplicate channel name 'X2'");
}

TEST(ConfigErrors, ChannelTableOutOfRange) {
  const std::string text =
      replace_once(sim_text(), "{name: Z2, table: 1, dof: z}", "{name: Z2, table: 2, dof: z}");
  expect_error(errors_of(text), "channels[5].table", line_of(text, "{name: Z2, table: 2"),
               "table index 2 out of range");
}

TEST(ConfigErrors, DuplicateActuatorName) {
  const std::string text = replace_once(sim_text(), "{name: T2_Y2,", "{name: T2_Y1,");
  expect_error(errors_of(text), "tables[1].actuators[7].name",
               line_of(text, "{name: T2_Y1, position_m: [-1.0"), "duplicate actuator name");
}

TEST(ConfigErrors, MissingSection) {
  const std::string text = replace_once(sim_text(), "\nlimits:", "\nunused_limits:");
  const auto errors = errors_of(text);
  expect_error(errors, "limits", line_of(text, "rig:"), "missing required key");
  expect_error(errors, "unused_limits", line_of(text, "unused_limits:"), "unknown key");
}

TEST(ConfigErrors, BadEnumSuggests) {
  const std::string text = replace_once(sim_text(), "kind: sim\n", "kind: simm\n");
  expect_error(errors_of(text), "backend.kind", line_of(text, "kind: simm"),
               "'simm' is not one of: sim, comedi; did you mean 'sim'?");
}

TEST(ConfigErrors, FaultOnUnknownActuator) {
  const std::string text = replace_once(
      sim_text(), "    faults: []",
      "    faults:\n      - {time_s: 1, kind: sensor_bias, actuator: T1_X9, sensor: pressure, "
      "bias: 1.0e5}");
  expect_error(errors_of(text), "backend.sim.faults[0].actuator", line_of(text, "T1_X9"),
               "did you mean 'T1_X1'?");
}

TEST(ConfigErrors, AnIoHangNeedsItsDurationAndNoActuator) {
  const std::string text =
      replace_once(sim_text(), "    faults: []", "    faults:\n      - {time_s: 1, kind: io_hang}");
  expect_error(errors_of(text), "backend.sim.faults[0].duration_s", line_of(text, "io_hang"),
               "missing required key");
  const std::string ok =
      replace_once(sim_text(), "    faults: []",
                   "    faults:\n      - {time_s: 1, kind: io_hang, duration_s: 2}");
  const auto parsed = parse_rig_config(ok, kName);
  ASSERT_TRUE(parsed.ok()) << join(parsed.errors);
}

TEST(ConfigErrors, AComediRigNeedsItsSupplyTransducer) {
  // Without it no supply loss could latch and `hydraulics on` could not see the pressure.
  std::string text = read_text(shipped_config_path("comedi-example.yaml"));
  const auto at = text.find("    supply_pressure_input:");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) + 1 - at);
  // A missing key is placed where its map starts: the comedi map's first key.
  expect_error(errors_of(text), "backend.comedi.supply_pressure_input",
               line_of(text, "    pacing:"), "missing required key");
}

TEST(ConfigErrors, MoreChannelsThanTheServoThreadRecordsAreRefused) {
  // The servo thread records 24 channels (every DOF of four tables); a 25th would read zeros
  // and the iteration would grow its drive for ever.
  std::string more;
  for (int i = 0; i < 19; ++i) more += "  - {name: C" + std::to_string(i) + ", table: 0, dof: x}\n";
  const std::string text = replace_once(sim_text(), "  - {name: Z2, table: 1, dof: z}\n",
                                        "  - {name: Z2, table: 1, dof: z}\n" + more);
  expect_error(errors_of(text), "channels", line_of(text, "{name: X1"),
               "at most 24 controlled channels are supported, got 25");
}

TEST(ConfigErrors, TwentyThousandChannelsAreOneErrorTheCapNotOnePerPair) {
  // The trial: 20,000 channels took 11.9 s of pairwise checks (100,000: over 30 s, 400 MB).
  // The cap is checked first and alone: one error, not 19,999 duplicates.
  std::string many;
  for (int i = 0; i < 20000; ++i)
    many += "  - {name: C" + std::to_string(i) + ", table: 0, dof: x}\n";
  const std::string text = replace_once(sim_text(), "  - {name: Z2, table: 1, dof: z}\n",
                                        "  - {name: Z2, table: 1, dof: z}\n" + many);
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 1u) << errors.front().str();
  EXPECT_NE(errors.front().str().find("at most 24 controlled channels are supported, got 20006"),
            std::string::npos)
      << errors.front().str();
}

TEST(ConfigErrors, EveryErrorIsReportedInOnePass) {
  std::string text = replace_once(sim_text(), "fs_hz: 1000 ", "fs_hz: fast ");
  text = replace_once(text, "\nlimits:", "\nlimtis:");
  text = replace_once(text, "seed: 7", "seed: -7");
  const auto errors = errors_of(text);
  EXPECT_GE(errors.size(), 4u) << join(errors);
}

TEST(ConfigErrors, YamlSyntaxErrorHasItsLine) {
  const std::string text = replace_once(sim_text(), "  fs_hz: 1000", "  fs_hz: [1000");
  const auto errors = errors_of(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].message.find("YAML syntax error"), std::string::npos);
  EXPECT_GT(errors[0].line, 0);
}

TEST(ConfigErrors, MissingFileIsNamed) {
  const auto r = load_rig_config("/nonexistent/rig.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].str(),
            "/nonexistent/rig.yaml: cannot open the file: No such file or directory");
  // A relative path: the working directory it was looked for in (issue 25, a newcomer's
  // `--config config/sim.yaml` from another folder).
  const auto relative = load_rig_config("no-such-dir/rig.yaml");
  ASSERT_FALSE(relative.ok());
  EXPECT_NE(relative.errors[0].str().find("No such file or directory (relative to the working "
                                          "directory " +
                                          std::filesystem::current_path().string() + ")"),
            std::string::npos)
      << relative.errors[0].str();
}

TEST(ConfigErrors, GeometryThatCannotReachAllDofs) {
  // All eight of table 2's actuators vertical: no X/Y/yaw authority.
  std::string text = sim_text();
  for (const char* name : {"T2_X1", "T2_X2", "T2_Y1", "T2_Y2"}) {
    const auto at = text.find(std::string("{name: ") + name);
    const auto dir = text.find("direction: [", at);
    const auto end = text.find(']', dir);
    text.replace(dir, end - dir + 1, "direction: [0, 0, 1]");
  }
  expect_error(errors_of(text), "tables[1].actuators", line_of(text, "{name: T2_Z1"),
               "Jacobian rank < 6");
}

TEST(DidYouMean, SuggestsOnlyNearMisses) {
  EXPECT_EQ(closest_match("tabels", {"rig", "tables", "channels"}), "tables");
  EXPECT_EQ(closest_match("zzzzzz", {"rig", "tables", "channels"}), "");
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3);
}

}  // namespace
}  // namespace shake::config::config_errors_test
