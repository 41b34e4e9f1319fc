// `shaketabled --config FILE --check-config`: summary and exit 0, or every error and exit 2.
#include <gtest/gtest.h>

#include "run_process.hpp"

namespace {

using shake::test::run_process;

std::string daemon(const std::string& args) {
  return std::string(SHAKETABLED) + " " + args;
}

TEST(CheckConfig, ShippedSimConfigPrintsSummaryAndExitsZero) {
  const auto r =
      run_process(daemon("--config " SHAKE_SOURCE_DIR "/config/sim.yaml --check-config"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("configuration OK"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("16 in all"), std::string::npos) << r.output;
}

TEST(CheckConfig, TypoInTablesExitsTwoNamingKeyLineAndSuggestion) {
  const auto r = run_process(daemon("--config " SHAKE_FIXTURES "/tabels.yaml --check-config"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("tabels.yaml:35:1: tabels: unknown key; did you mean 'tables'?"),
            std::string::npos)
      << r.output;
}

TEST(CheckConfig, UnknownArgumentIsAUsageError) {
  const auto r = run_process(daemon("--config x.yaml --frobnicate"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown argument '--frobnicate'"), std::string::npos) << r.output;
}

TEST(CheckConfig, MissingFileExitsTwo) {
  const auto r = run_process(daemon("--config /nonexistent.yaml --check-config"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent.yaml: cannot open the file"), std::string::npos);
}

TEST(CheckConfig, VirtualTimeIsRefusedWithComediBeforeAnythingStarts) {
  // Virtual time on real hardware would move valves on a clock that is not the rig's.
  const std::string dir = ::testing::TempDir();
  const auto r = run_process(daemon("--config " SHAKE_SOURCE_DIR
                                    "/config/comedi-example.yaml --virtual-time --socket " +
                                    dir + "/vt.sock --data-dir " + dir + "/vt-data"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--virtual-time needs the simulated backend"), std::string::npos)
      << r.output;
}

}  // namespace
