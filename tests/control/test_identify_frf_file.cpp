// FRF files: exact round trip, checks against the rig, located errors, perturbation.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "control/identify/frf_perturb.hpp"
#include "support/shipped_rig.hpp"

namespace identify_frf_file_test {
namespace {

using namespace shake::control;

const std::vector<std::string> kNames{"X1", "Y1", "Z1", "X2", "Y2", "Z2"};

/// An FRF of `names` x `names` on the lines of a `segment`-point Welch grid at 1 kHz.
Frf sample_frf(const std::vector<std::string>& names = kNames, int segment = 256) {
  Frf frf;
  frf.outputs = frf.inputs = names;
  frf.fs_hz = 1000.0;
  frf.segment = segment;
  frf.band_hz = {0.1, 20.0};
  frf.rig = "test rig, 13 t specimen";
  const auto n = static_cast<Eigen::Index>(names.size());
  const Eigen::Index lines = segment / 2 + 1;
  frf.f_hz.resize(lines);
  frf.h = LineMatrices(n, n, lines);
  frf.coherence.resize(n, lines);
  for (Eigen::Index k = 0; k < lines; ++k) {
    frf.f_hz[k] = line_frequency_hz(k, segment, 1000.0);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j)
        // Diagonally dominant: invertible on every line, as an FRF that fits the rig must be.
        frf.h[k](i, j) = std::polar((i == j ? 1.0 : 0.1 / (1.0 + static_cast<double>(i + j))) /
                                        (1.0 + 0.01 * static_cast<double>(k)),
                                    0.01 * static_cast<double>(k * (i + 1)));
      frf.coherence(i, k) = 1.0 - 1.0 / (3.0 + static_cast<double>(k + i));
    }
  }
  return frf;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shake_dsp_" + name)).string();
}

using shake::test::sim_rig;

std::string load_error(const std::string& text) {
  try {
    parse_frf_csv(text, "bad.csv");
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IdentifyFrfFile, SaveThenLoadIsExact) {
  const Frf frf = sample_frf();
  const std::string path = temp_path("roundtrip.csv");
  save_frf_csv(path, frf);
  const Frf back = load_frf_csv(path);
  EXPECT_EQ(back.outputs, frf.outputs);
  EXPECT_EQ(back.inputs, frf.inputs);
  EXPECT_EQ(back.fs_hz, frf.fs_hz);
  EXPECT_EQ(back.segment, frf.segment);
  EXPECT_EQ(back.band_hz, frf.band_hz);
  EXPECT_EQ(back.rig, frf.rig);
  EXPECT_EQ(back.f_hz, frf.f_hz);
  EXPECT_EQ(back.h.data(), frf.h.data());  // shortest round-trip formatting: bit-exact
  EXPECT_EQ(back.coherence, frf.coherence);
  std::filesystem::remove(path);
}

// A campaign on sim-array4.yaml writes a 24 x 24 FRF (1177 columns): it must load again.
TEST(IdentifyFrfFile, TwentyFourChannelsSaveAndLoad) {
  std::vector<std::string> names;
  for (int c = 0; c < 24; ++c) names.push_back("C" + std::to_string(c + 1));
  const Frf frf = sample_frf(names, 64);
  const std::string path = temp_path("twenty_four.csv");
  save_frf_csv(path, frf);
  const Frf back = load_frf_csv(path);
  EXPECT_EQ(back.inputs, frf.inputs);
  EXPECT_EQ(back.h.data(), frf.h.data());
  std::filesystem::remove(path);
}

TEST(IdentifyFrfFile, HeaderOnlyFileInfersChannelsRateAndSegment) {
  const std::string text =
      "f_hz,H_A_A_re,H_A_A_im,H_A_B_re,H_A_B_im,coh_A\n"
      "0,1,0,0.5,0,0.9\n250,1,0.1,0.5,0.2,0.95\n500,0.9,0.2,0.4,0.1,0.99\r\n";
  const Frf frf = parse_frf_csv(text, "minimal.csv");
  EXPECT_EQ(frf.outputs, std::vector<std::string>{"A"});
  EXPECT_EQ(frf.inputs, (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(frf.fs_hz, 1000.0);
  EXPECT_EQ(frf.segment, 4);
  EXPECT_EQ(frf.h[1](0, 1), cplx(0.5, 0.2));
}

TEST(IdentifyFrfFile, BadFieldsNameTheFileLineAndColumn) {
  const std::string head = "# fs_hz: 1000\nf_hz,H_A_A_re,H_A_A_im,coh_A\n";
  EXPECT_EQ(load_error(head + "0,1,0,0.5\n1,1,x,0.5\n"),
            "bad.csv:4:5: H_A_A_im: 'x' is not a number");
  EXPECT_EQ(load_error(head + "0,1,0\n"),
            "bad.csv:3: expected 4 fields (as in the header), found 3");
  EXPECT_EQ(load_error(head + "0,1,0,1.5\n"), "bad.csv:3: coh_A: coherence must be within [0, 1]");
  EXPECT_EQ(load_error(head + "1,1,0,0.5\n1,1,0,0.5\n"),
            "bad.csv:4:1: f_hz: frequencies must increase");
  EXPECT_EQ(load_error("# fs_hz: fast\nf_hz,H_A_A_re,H_A_A_im,coh_A\n0,1,0,1\n"),
            "bad.csv:1: fs_hz: 'fast' is not a number");
  EXPECT_EQ(load_error("f_hz,H_A_A_re,H_A_A_im,H_A_B_re,coh_A\n0,1,0,1,1\n"),
            "bad.csv:1: header: column 5 is 'coh_A', expected 'H_A_B_im'");
  EXPECT_EQ(load_error(head + "0,1,0,0.5\n"),
            "bad.csv:3: segment: one frequency line gives no Welch segment length: add "
            "'# segment: N' to the header");  // found by fuzz_frf_csv: segment 0 was accepted
  EXPECT_EQ(load_error(""), "bad.csv:1: the file is empty (no header line)");
  EXPECT_EQ(load_error(head), "bad.csv:2: no data rows after the header");
  EXPECT_EQ(load_error("f_hz,a,b\n0,1,2\n"),
            "bad.csv:1: header: no channels: expected H_<out>_<in>_re/_im and coh_<out> columns");
}

TEST(IdentifyFrfFile, AFileCutShortIsRefusedByItsLineCount) {
  // The trial's file: the lines of a saved FRF cut off part way (a copy that stopped).
  const std::string path = temp_path("cut_short.csv");
  save_frf_csv(path, sample_frf());
  std::ifstream in(path);
  std::string text, line;
  int kept = 0;
  while (std::getline(in, line) && kept < 9 + 40) {  // the header and 40 of the 129 lines
    text += line + "\n";
    ++kept;
  }
  std::filesystem::remove(path);
  ASSERT_NE(text.find("# lines: 129\n"), std::string::npos) << "the writer says how many";
  const std::string e = load_error(text);
  EXPECT_NE(e.find("lines: 40 frequency lines where '# lines: 129'"), std::string::npos) << e;
  EXPECT_NE(e.find("the file is cut short"), std::string::npos) << e;
}

TEST(IdentifyFrfFile, MissingFileIsNamed) {
  try {
    load_frf_csv("/nonexistent/frf.csv");
    FAIL();
  } catch (const shake::config::InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/frf.csv: cannot open the file: No such file or directory");
  }
}

TEST(IdentifyFrfFile, CheckAgainstTheRigSaysWhatDoesNotMatch) {
  Frf frf = sample_frf();
  EXPECT_TRUE(check_frf_against_rig(frf, sim_rig()).empty());
  frf.rig = "another specimen";  // a normal input: not a mismatch
  EXPECT_TRUE(check_frf_against_rig(frf, sim_rig()).empty());
  frf.fs_hz = 500.0;
  frf.inputs[2] = "Q9";
  const auto problems = check_frf_against_rig(frf, sim_rig());
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0],
            "inputs [X1 Y1 Q9 X2 Y2 Z2] differ from the rig's channels [X1 Y1 Z1 X2 Y2 Z2]");
  EXPECT_EQ(problems[1], "fs_hz is 500, the rig runs at 1000");
}

TEST(IdentifyFrfPerturb, RotatesThePhaseInTheBandAndScalesTheMagnitude) {
  const Frf frf = sample_frf();
  const Frf p = perturb_frf(frf, {90.0, {5.0, 100.0}, 6.0, 2.0});
  const double gain = std::pow(10.0, 6.0 / 20.0);
  const cplx inside = std::polar(gain, std::numbers::pi / 2.0);
  for (Eigen::Index k = 0; k < frf.f_hz.size(); ++k) {
    const double f = frf.f_hz[k];
    if (f >= 5.0 && f <= 100.0) {
      EXPECT_LT((p.h[k] - frf.h[k] * inside).norm(), 1e-12 * frf.h[k].norm()) << f;
    } else if (f <= 3.0 || f >= 102.0) {
      EXPECT_EQ(p.h[k], frf.h[k]) << f;
    } else {  // the smooth edge: a rotation between 0 and 90 degrees
      const double angle = std::arg(p.h[k](0, 0) / frf.h[k](0, 0));
      EXPECT_GT(angle, 0.0);
      EXPECT_LT(angle, std::numbers::pi / 2.0);
    }
  }
  EXPECT_EQ(p.coherence, frf.coherence);
}

}  // namespace
}  // namespace identify_frf_file_test
