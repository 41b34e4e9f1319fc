// Every shipped ground motion parses with the NPTS and PGA of SOURCES.md; damaged files give
// an error that names the file and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "config/diagnostic.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/at2_loader.hpp"

namespace reference_at2_test {
namespace {

using namespace shake::control;

const std::string kDir = SHAKE_DATA_DIR "/ground_motions";

struct Expected {
  int npts = 0;
  double dt = 0.0, pga = 0.0;
};

/// `## file` sections of SOURCES.md with their `- NPTS: n ... DT: dt s ... PGA: p g` line.
std::map<std::string, Expected> sources() {
  std::map<std::string, Expected> out;
  std::istringstream in(read_text_file(kDir + "/SOURCES.md"));
  const std::regex facts(R"(NPTS: (\d+) .*DT: ([0-9.]+) s .*PGA: ([0-9.]+) g)");
  std::string line, file;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) file = line.substr(3);
    std::smatch m;
    if (!file.empty() && std::regex_search(line, m, facts))
      out[file] = {std::stoi(m[1]), std::stod(m[2]), std::stod(m[3])};
  }
  return out;
}

std::string error_of(const std::string& text, const std::string& name) {
  try {
    parse_at2(text, name);
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ReferenceAt2, EveryShippedFileParsesWithTheNptsAndPeakOfItsSources) {
  const auto expected = sources();
  ASSERT_EQ(expected.size(), 9u);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    const std::string name = entry.path().filename().string();
    if (name == "SOURCES.md") continue;
    ++files;
    ASSERT_TRUE(expected.count(name)) << name << " is not described in SOURCES.md";
    const Expected& e = expected.at(name);
    const GroundMotion m = load_at2(entry.path().string());
    EXPECT_EQ(m.npts, e.npts) << name;
    EXPECT_EQ(m.g.size(), e.npts) << name;
    EXPECT_DOUBLE_EQ(m.dt_s, e.dt) << name;
    EXPECT_NEAR(m.peak_g(), e.pga, 0.5e-4) << name;  // SOURCES.md gives 4 decimals
    EXPECT_EQ(m.units, "G") << name;
  }
  EXPECT_EQ(files, 9);
}

TEST(ReferenceAt2, FirstValuesOfEachDialectAreRead) {
  EXPECT_DOUBLE_EQ(load_at2(kDir + "/elcentro1940_IELC180.AT2").g[1], -.6028715E-02);
  EXPECT_DOUBLE_EQ(load_at2(kDir + "/kobe1995_NIS090.AT2").g[0], 0.233833E-06);
  EXPECT_DOUBLE_EQ(load_at2(kDir + "/northridge1994_ARL360.at2").g[4], .1469841E-02);
  const GroundMotion w2 = load_at2(kDir + "/elcentro1940_RSN6_ELC180.AT2");
  EXPECT_DOUBLE_EQ(w2.g[0], .9984852E-03);
  EXPECT_EQ(w2.title, "Imperial Valley-02, 5/19/1940, El Centro Array #9, 180");
}

TEST(ReferenceAt2, TruncatedFileNamesTheFileAndItsLastLine) {
  const std::string text = read_text_file(kDir + "/elcentro1940_IELC180.AT2");
  // Keep the header and 10 data rows (50 values) of 4000.
  std::size_t cut = 0;
  for (int i = 0; i < 14; ++i) cut = text.find('\n', cut) + 1;
  EXPECT_EQ(
      error_of(text.substr(0, cut), "IELC180.AT2"),
      "IELC180.AT2:14: NPTS: truncated: NPTS = 4000 (line 4) but the data ends after 50 values");
}

TEST(ReferenceAt2, NptsMismatchNamesTheLineOfTheExtraValue) {
  const std::string text =
      "TITLE\nEVENT\nACCELERATION IN UNITS OF G\nNPTS=  3, DT= .01000 SEC\n 0.1 0.2\n 0.3 0.4\n";
  EXPECT_EQ(error_of(text, "short.AT2"), "short.AT2:6:6: NPTS: more values than NPTS = 3 (line 4)");
}

TEST(ReferenceAt2, NonNumericFieldNamesLineAndColumn) {
  std::string text = read_text_file(kDir + "/kobe1995_NIS090.AT2");
  const std::size_t row7 = [&] {
    std::size_t p = 0;
    for (int i = 0; i < 6; ++i) p = text.find('\n', p) + 1;
    return p;
  }();
  text.replace(row7 + 3, 5, "x.y.z");  // line 7, columns 4..8
  EXPECT_EQ(error_of(text, "NIS090.AT2").rfind("NIS090.AT2:7:", 0), 0u)
      << error_of(text, "NIS090.AT2");
  EXPECT_NE(error_of(text, "NIS090.AT2").find("is not a number"), std::string::npos);
}

TEST(ReferenceAt2, EmptyAndHeaderlessFilesAreRefused) {
  EXPECT_EQ(error_of("", "empty.AT2"), "empty.AT2:1: the file is empty");
  EXPECT_EQ(error_of("\r\n\r\n", "blank.AT2"), "blank.AT2:1: the file is empty");
  EXPECT_EQ(error_of("A\nB\nC\n0.1 0.2\n", "nohead.AT2"),
            "nohead.AT2:4: NPTS: no 'NPTS=..., DT=...' (or 'n dt NPTS, DT') line in the header");
  EXPECT_EQ(error_of("A\nB\nUNITS OF G\nNPTS= 0, DT= .01\n", "zero.AT2"),
            "zero.AT2:4: NPTS: NPTS must be a positive integer");
  try {
    load_at2(SHAKE_TEST_DATA_DIR "/missing.AT2");
    FAIL();
  } catch (const shake::config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.AT2: cannot open the file"), std::string::npos);
  }
}

TEST(ReferenceAt2, CentimetreUnitsAreConvertedToG) {
  const GroundMotion m = parse_at2(
      "T\nE\nACCELERATION TIME HISTORY IN UNITS OF CM/SEC/SEC\nNPTS= 2, DT= .02 SEC\n980.665 "
      "-490.3325\n",
      "cm.AT2");
  EXPECT_DOUBLE_EQ(m.g[0], 1.0);
  EXPECT_DOUBLE_EQ(m.g[1], -0.5);
}

TEST(ReferenceAt2, FixtureFilesInTheFourDialectsParse) {
  for (const char* name :
       {"tiny_old_peer.AT2", "tiny_nga_west1.AT2", "tiny_nga_west2.AT2", "tiny_pea_crcrlf.AT2"}) {
    const GroundMotion m = load_at2(std::string(SHAKE_TEST_DATA_DIR "/") + name);
    EXPECT_EQ(m.npts, 7) << name;
    EXPECT_DOUBLE_EQ(m.dt_s, 0.01) << name;
    EXPECT_DOUBLE_EQ(m.g[6], -0.07) << name;
    EXPECT_DOUBLE_EQ(m.peak_g(), 0.07) << name;
  }
}

}  // namespace
}  // namespace reference_at2_test
