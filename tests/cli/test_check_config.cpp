// `shaketabled --config FILE --check-config`: summary and exit 0, or every error and exit 2.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "run_process.hpp"

namespace check_config_test {
namespace {

using shake::test::run_process;

std::string daemon(const std::string& args) {
  return std::string(SHAKETABLED) + " " + args;
}

/// A fresh folder for one test's files.
std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// The shipped simulated rig naming a group and a user that exist on no machine.
std::filesystem::path rig_with_missing_accounts(const std::filesystem::path& dir) {
  std::ifstream in(SHAKE_SOURCE_DIR "/config/sim.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string rig = text.str();
  for (const auto& [from, to] : {std::pair<std::string, std::string>{
                                     "  motion_users: []", "  motion_users: [no-such-user-shk]"},
                                 {"  motion_groups: []",
                                  "  motion_groups: [root, no-such-group-shk]\n"
                                  "  socket_group: no-such-socket-group-shk"}}) {
    const auto at = rig.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) rig.replace(at, from.size(), to);
  }
  const auto path = dir / "rig.yaml";
  std::ofstream(path) << rig;
  return path;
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

TEST(CheckConfig, AGroupOrUserThatDoesNotExistIsAnErrorWithItsLine) {
  // What start-up refuses, --check-config refuses (before, it said "configuration OK").
  const auto rig = rig_with_missing_accounts(fresh_dir("accounts"));
  const auto r = run_process(daemon("--config " + rig.string() + " --check-config"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(std::regex_search(
      r.output, std::regex(R"(rig\.yaml:[0-9]+:[0-9]+: daemon\.motion_groups\[1\]: no group )"
                           R"(named 'no-such-group-shk')")))
      << r.output;
  EXPECT_NE(r.output.find("daemon.motion_users[0]: no user named 'no-such-user-shk'"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("daemon.socket_group: no group named 'no-such-socket-group-shk'"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("daemon.motion_groups[0]"), std::string::npos) << "root exists";
  EXPECT_EQ(r.output.find("configuration OK"), std::string::npos) << r.output;
}

TEST(CheckConfig, ARefusedStartLeavesNoSocketAndMakesNoFolder) {
  // Before: the data folder was made first and the socket bound before its group was looked
  // up, and both stayed behind.
  const auto dir = fresh_dir("refused-start");
  const auto rig = rig_with_missing_accounts(dir);
  const auto r =
      run_process(daemon("--config " + rig.string() + " --socket " + (dir / "s.sock").string() +
                         " --data-dir " + (dir / "data").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("daemon.socket_group: no group named"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.sock"));
  EXPECT_FALSE(std::filesystem::exists(dir / "data"));
}

// What a newcomer meets first (issue 25): the shipped config's /run/shaketabled does not exist
// for a user, and a data folder it cannot make; each says which option picks another place.
TEST(CheckConfig, ASocketOrDataFolderItCannotUseNamesTheOptionThatPicksAnother) {
  const auto dir = fresh_dir("places");
  std::ifstream in(SHAKE_SOURCE_DIR "/config/sim-bare.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string rig = text.str();
  const auto at = rig.find("  socket_group:");
  if (at != std::string::npos) rig.erase(at, rig.find('\n', at) + 1 - at);
  std::ofstream(dir / "rig.yaml") << rig;
  const std::string config = "--virtual-time --config " + (dir / "rig.yaml").string();
  auto r = run_process(daemon(config + " --socket /nonexistent-shake-dir/s.sock --data-dir " +
                              (dir / "data").string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(
      r.output.find("No such file or directory (errno 2) (--socket PATH picks another place than "
                    "/nonexistent-shake-dir/s.sock)"),
      std::string::npos)
      << r.output;
  std::ofstream(dir / "file") << "a file, not a folder";
  r = run_process(daemon(config + " --socket " + (dir / "s.sock").string() + " --data-dir " +
                         (dir / "file" / "data").string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("(--data-dir DIR picks another place than " +
                          (dir / "file" / "data").string() + ")"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "s.sock"));
}

TEST(CheckConfig, UnknownArgumentIsAUsageError) {
  const auto r = run_process(daemon("--config x.yaml --frobnicate"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown argument '--frobnicate'"), std::string::npos) << r.output;
}

TEST(CheckConfig, HelpListsEveryFlagAndAMissingValueIsAUsageError) {
  auto r = run_process(daemon("--help"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* flag : {"--config FILE", "--check-config", "--probe", "--socket PATH",
                           "--data-dir DIR", "--virtual-time", "--log-level LEVEL"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag << "\n" << r.output;
  }
  r = run_process(daemon("--check-config --config"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("shaketabled: --config needs a value"), std::string::npos) << r.output;
  r = run_process(daemon("--config x.yaml --log-level loud"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown --log-level 'loud'"), std::string::npos) << r.output;
}

TEST(CheckConfig, MissingFileExitsTwo) {
  const auto r = run_process(daemon("--config /nonexistent.yaml --check-config"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("/nonexistent.yaml: cannot open the file"), std::string::npos);
}

TEST(CheckConfig, VirtualTimeIsRefusedWithComediBeforeAnythingStarts) {
  // Virtual time on real hardware would move valves on a clock that is not the rig's.
  // The example without its group (this machine need not have it; that refusal comes first).
  const std::string dir = fresh_dir("virtual-time").string();
  std::ifstream in(SHAKE_SOURCE_DIR "/config/comedi-example.yaml");
  std::ofstream rig(dir + "/rig.yaml");
  for (std::string line; std::getline(in, line);) {
    if (line.find("motion_groups:") != std::string::npos) line = "  motion_groups: []";
    if (line.find("socket_group:") == std::string::npos) rig << line << "\n";
  }
  rig.close();
  const auto r = run_process(daemon("--config " + dir + "/rig.yaml --virtual-time --socket " + dir +
                                    "/vt.sock --data-dir " + dir + "/vt-data"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("--virtual-time needs the simulated backend"), std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/vt-data")) << "a refused start makes no folder";
  EXPECT_FALSE(std::filesystem::exists(dir + "/vt.sock"));
}

}  // namespace
}  // namespace check_config_test
