// `shakectl friction` against the daemon on the bare tables: refused until the servo holds,
// then it measures the plant's friction (not the feed-forward's setting) and prints the `set`
// that feeds it forward, which the daemon then takes.
#include <gtest/gtest.h>

#include <regex>

#include "daemon_process.hpp"

namespace shake::test::friction_command_test {
namespace {

TEST(DaemonFriction, MeasuresThePlantAndPrintsTheSetThatFeedsItForward) {
  // The bare tables' seals at 300 N; the servo's feed-forward stays at the file's.
  DaemonProcess d(rig_with(test_rig_text(), "coulomb_friction_n: 500", "coulomb_friction_n: 300"));
  const ProcessResult idle = d.ctl("friction");
  EXPECT_NE(idle.exit_code, 0);
  EXPECT_NE(idle.output.find("wrong_state"), std::string::npos) << idle.output;
  EXPECT_NE(idle.output.find("hydraulics on"), std::string::npos) << idle.output;

  ASSERT_EQ(d.ctl("hydraulics on").exit_code, 0) << d.log();
  const ProcessResult measured = d.ctl("friction");
  ASSERT_EQ(measured.exit_code, 0) << measured.output << d.log();
  std::printf("%s", measured.output.c_str());
  EXPECT_NE(measured.output.find("friction: ok, 16 actuators"), std::string::npos)
      << measured.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(measured.output, m,
                                std::regex(R"(median: Coulomb (\d+) N, viscous (-?\d+) N s/m)")))
      << measured.output;
  EXPECT_NEAR(std::stod(m[1]), 300.0, 15.0);
  ASSERT_TRUE(std::regex_search(
      measured.output, m,
      std::regex(
          R"(to feed it forward now: shakectl (set servo\.friction_compensation\.coulomb_n \d+))")))
      << measured.output;
  const std::string line = m[1].str();
  const std::string value = line.substr(line.rfind(' ') + 1);
  const ProcessResult set = d.ctl(line);
  EXPECT_EQ(set.exit_code, 0) << set.output;
  // The file's feed-forward (sim-bare.yaml's 497 N, measured on its own actuators) replaced.
  EXPECT_NE(set.output.find("old=497"), std::string::npos) << set.output;
  EXPECT_NE(set.output.find("value=" + value), std::string::npos) << set.output;
  EXPECT_NE(d.log().find("friction: median Coulomb"), std::string::npos);
  UnixClient c(d.socket());
  EXPECT_EQ(request(c, {{"cmd", "status"}})["state"], "armed") << "the servo holds after it";
  EXPECT_EQ(d.stop(), 0) << d.log();
}

}  // namespace
}  // namespace shake::test::friction_command_test
