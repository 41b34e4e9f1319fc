// Duplicate keys, found by fuzzing the config loader (tests/fuzz/config/regressions): yaml-cpp
// keeps the first and drops the rest, so a tighter `limits:` block appended to a rig was
// ignored while `--check-config` said OK. Every duplicate is now an error naming both lines.
#include <gtest/gtest.h>

#include "config/config_text.hpp"
#include "config/load.hpp"

namespace shake::config::config_duplicates_test {
namespace {

using shake::test::line_of;
using shake::test::read_text;
using shake::test::replace_once;
using shake::test::shipped_config_path;

TEST(ConfigDuplicates, AnAppendedLimitsBlockIsAnErrorNamingBothLines) {
  const std::string path =
      std::string(SHAKE_SOURCE_DIR) + "/tests/fuzz/config/regressions/duplicate_limits_block.yaml";
  const auto r = parse_rig_config(read_text(path), "rig.yaml");
  ASSERT_FALSE(r.ok()) << "the second limits block was silently ignored";
  ASSERT_EQ(r.errors.size(), 1u) << join(r.errors);
  EXPECT_EQ(r.errors[0].str(),
            "rig.yaml:156:1: limits: duplicate key: 'limits' is given at lines 101 and 156 (only "
            "the first would count); give it once");
}

TEST(ConfigDuplicates, NestedAndListedDuplicatesAreFoundWithTheirPath) {
  const std::string sim = read_text(shipped_config_path("sim.yaml"));
  std::string text =
      replace_once(sim, "  rotation_rad: 0.02\n", "  rotation_rad: 0.02\n  rotation_rad: 0.5\n");
  const int line = line_of(text, "  rotation_rad: 0.5");
  auto r = parse_rig_config(text, "rig.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors[0].str(), "rig.yaml:" + std::to_string(line) +
                                   ":3: limits.rotation_rad: duplicate key: 'rotation_rad' is "
                                   "given at lines " +
                                   std::to_string(line - 1) + " and " + std::to_string(line) +
                                   " (only the first would count); give it once");
  // A key repeated inside the first actuator of the first table (a flow mapping).
  text = replace_once(sim, "direction: [0, 0, 1], stroke_m: 0.25}\n      - {name: T1_Z2",
                      "direction: [0, 0, 1], stroke_m: 0.25, stroke_m: 0.5}\n      - {name: T1_Z2");
  r = parse_rig_config(text, "rig.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.errors[0].key.find("tables[0].actuators[0].stroke_m"), std::string::npos)
      << join(r.errors);
}

TEST(ConfigDuplicates, AliasesAreNotDuplicates) {
  const std::string sim = read_text(shipped_config_path("sim.yaml"));
  const std::string text = replace_once(sim, "  displacement_m: [0.10, 0.10, 0.08]\n",
                                        "  displacement_m: &d [0.10, 0.10, 0.08]\n");
  EXPECT_TRUE(parse_rig_config(text, "rig.yaml").ok()) << join(parse_rig_config(text, "r").errors);
}

}  // namespace
}  // namespace shake::config::config_duplicates_test
