// `shakectl config-reference` as a real process: it prints exactly what
// docs/configuration.md holds between its config-reference markers, offline.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "run_process.hpp"

namespace shakectl_config_reference_test {
namespace {

using shake::test::run_process;

std::string ctl(const std::string& args) {
  return std::string(SHAKECTL) + " " + args;
}

std::string docs_block() {
  std::ifstream in(SHAKE_SOURCE_DIR "/docs/configuration.md");
  std::stringstream s;
  s << in.rdbuf();
  const std::string page = s.str();
  const std::string begin = "<!-- config-reference: begin -->\n";
  const auto b = page.find(begin);
  const auto e = page.find("<!-- config-reference: end -->");
  if (b == std::string::npos || e == std::string::npos || e < b) return "(no markers)";
  return page.substr(b + begin.size(), e - b - begin.size());
}

TEST(ShakectlConfigReference, PrintsTheDocsTablesWithoutADaemonOrAFile) {
  // From another folder, with no socket: the shipped rigs are built in.
  const auto r = run_process("cd / && " + ctl("--socket /nonexistent config-reference"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, docs_block())
      << "docs/configuration.md's reference is not what `shakectl config-reference` prints: "
         "paste its output between the config-reference markers";
}

TEST(ShakectlConfigReference, TakesNoArgumentsAndIsListed) {
  auto r = run_process(ctl("config-reference sim.yaml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("takes no arguments"), std::string::npos) << r.output;
  r = run_process(ctl("config-reference --help"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("usage: shakectl config-reference", 0), 0u) << r.output;
  r = run_process(ctl("--help"));
  EXPECT_NE(r.output.find("config-reference"), std::string::npos) << r.output;
  // The other groups still want a verb.
  r = run_process(ctl("frf"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("usage: shakectl frf"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace shakectl_config_reference_test
