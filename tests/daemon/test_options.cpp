// shaketabled's command line (CLI11): every flag parses to its field as before, --help lists
// them all, and an unknown flag, a missing value or a bad level is an error that names it.
#include <gtest/gtest.h>

#include "daemon/options.hpp"

namespace options_test {
namespace {

using shake::daemon::parse_options;

TEST(DaemonOptions, EveryFlagParsesToItsField) {
  const auto p =
      parse_options({"--config", "rig.yaml", "--socket", "/tmp/s.sock", "--data-dir", "/tmp/d",
                     "--virtual-time", "--log-level", "debug", "--check-config", "--probe"});
  ASSERT_TRUE(p.options) << p.error;
  EXPECT_EQ(p.options->config_path, "rig.yaml");
  EXPECT_EQ(p.options->socket_path, "/tmp/s.sock");
  EXPECT_EQ(p.options->data_dir, "/tmp/d");
  EXPECT_TRUE(p.options->virtual_time);
  EXPECT_EQ(p.options->log_level, "debug");
  EXPECT_TRUE(p.options->check_config);
  EXPECT_TRUE(p.options->probe);
  EXPECT_FALSE(p.help);
}

TEST(DaemonOptions, DefaultsLeaveTheConfigsValues) {
  const auto p = parse_options({"--config", "rig.yaml"});
  ASSERT_TRUE(p.options) << p.error;
  EXPECT_FALSE(p.options->socket_path);
  EXPECT_FALSE(p.options->data_dir);
  EXPECT_FALSE(p.options->virtual_time || p.options->check_config || p.options->probe);
  EXPECT_EQ(p.options->log_level, "info");
}

TEST(DaemonOptions, AnOptionGivenTwiceTakesTheLastValueAsBefore) {
  const auto p = parse_options({"--config", "a.yaml", "--socket", "1", "--config", "b.yaml",
                                "--socket", "2", "--virtual-time", "--virtual-time"});
  ASSERT_TRUE(p.options) << p.error;
  EXPECT_EQ(p.options->config_path, "b.yaml");
  EXPECT_EQ(p.options->socket_path, "2");
  EXPECT_TRUE(p.options->virtual_time);
}

TEST(DaemonOptions, HelpAnywhereAsksForTheUsage) {
  EXPECT_TRUE(parse_options({"--help"}).help);
  EXPECT_TRUE(parse_options({"-h"}).help);
  EXPECT_TRUE(parse_options({"--config", "rig.yaml", "--help"}).help);
  const std::string usage = shake::daemon::usage();
  for (const char* flag : {"--config", "--check-config", "--probe", "--socket", "--data-dir",
                           "--virtual-time", "--log-level", "--help"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from\n" << usage;
  }
}

TEST(DaemonOptions, UnknownFlagsMissingValuesAndBadLevelsAreNamed) {
  const auto error = [](std::vector<std::string> args) {
    const auto p = parse_options(args);
    EXPECT_FALSE(p.options);
    EXPECT_FALSE(p.help);
    return p.error;
  };
  EXPECT_EQ(error({"--config", "x.yaml", "--frobnicate"}), "unknown argument '--frobnicate'");
  EXPECT_EQ(error({"--config", "x.yaml", "stray"}), "unknown argument 'stray'");
  EXPECT_EQ(error({"--config"}), "--config needs a value");
  EXPECT_EQ(error({"--config", "x.yaml", "--socket"}), "--socket needs a value");
  EXPECT_EQ(error({"--config", "x.yaml", "--data-dir"}), "--data-dir needs a value");
  EXPECT_EQ(error({"--config", "x.yaml", "--log-level"}), "--log-level needs a value");
  EXPECT_EQ(error({"--config", "x.yaml", "--log-level", "loud"}),
            "unknown --log-level 'loud' (trace, debug, info, warn or error)");
  EXPECT_EQ(error({"--virtual-time"}), "--config FILE is required");
}

}  // namespace
}  // namespace options_test
