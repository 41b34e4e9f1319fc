// FRFs found by fuzzing the FRF reader (tests/fuzz/frf_csv/regressions): an all-zero FRF
// "fitted the rig" and `# segment: 1e300` was accepted (and cast to int). Now an FRF that
// cannot be inverted in the control band is refused naming the lines, and every header value
// is range-checked with its line.
#include <gtest/gtest.h>

#include <string>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/identify/frf_check.hpp"
#include "control/identify/frf_csv.hpp"
#include "support/shipped_rig.hpp"

namespace identify_frf_degenerate_test {
namespace {

using namespace shake::control;

const std::string kFound = SHAKE_SOURCE_DIR "/tests/fuzz/frf_csv/regressions/";

using shake::test::sim_rig;

std::string load_error(const std::string& text) {
  try {
    parse_frf_csv(text, "bad.csv");
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

/// The shipped rig's channels, one line per frequency of `f`, H = gain * identity.
std::string frf_text(const std::string& meta, const std::vector<double>& f, double gain) {
  const std::vector<std::string> ch{"X1", "Y1", "Z1", "X2", "Y2", "Z2"};
  std::string out = meta + "f_hz";
  for (const auto& o : ch)
    for (const auto& i : ch) out += ",H_" + o + "_" + i + "_re,H_" + o + "_" + i + "_im";
  for (const auto& o : ch) out += ",coh_" + o;
  out += '\n';
  for (const double fk : f) {
    out += std::to_string(fk);
    for (std::size_t o = 0; o < ch.size(); ++o)
      for (std::size_t i = 0; i < ch.size(); ++i)
        out += o == i ? "," + std::to_string(gain) + ",0" : ",0,0";
    out += ",1,1,1,1,1,1\n";
  }
  return out;
}

TEST(IdentifyFrfDegenerate, AllZeroFrfDoesNotFitTheRig) {
  const Frf frf = load_frf_csv(kFound + "all_zero_fits_the_rig.csv");
  const auto problems = check_frf_against_rig(frf, sim_rig());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0],
            "H is zero or cannot be inverted (smallest / largest singular value below rcond "
            "0.001) in the control band 0.1-20 Hz on lines 1-5 (3.90625-19.5312 Hz)");
  try {
    require_frf_fits_rig(frf, sim_rig(), "zero.csv");
    FAIL() << "an all-zero FRF was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("zero.csv: FRF does not fit the rig: H is zero", 0), 0u)
        << e.what();
  }
}

TEST(IdentifyFrfDegenerate, ALineThatTheInverseWouldDropIsNamed) {
  Frf frf = parse_frf_csv(frf_text("# fs_hz: 1000\n", {0.0, 5.0, 10.0, 15.0, 20.0, 25.0}, 2.0),
                          "one_bad_line.csv");
  EXPECT_TRUE(check_frf_against_rig(frf, sim_rig()).empty());
  frf.h[2](3, 3) = 1e-4;  // X2 at 10 Hz: 2e4 times weaker than the rest, below rcond 1e-3
  const auto problems = check_frf_against_rig(frf, sim_rig());
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("on line 2 (10 Hz)"), std::string::npos) << problems[0];
}

TEST(IdentifyFrfDegenerate, OutOfBandLinesMayBeDegenerate) {
  Frf frf = parse_frf_csv(frf_text("# fs_hz: 1000\n", {0.0, 5.0, 10.0, 15.0, 20.0, 25.0}, 2.0),
                          "edges.csv");
  frf.h[0].setZero();  // DC and 25 Hz lie outside the iteration band 0.1-20 Hz
  frf.h[5].setZero();
  EXPECT_TRUE(check_frf_against_rig(frf, sim_rig()).empty());
}

TEST(IdentifyFrfDegenerate, SegmentOutOfRangeIsRefusedWithItsLine) {
  try {
    load_frf_csv(kFound + "segment_1e300.csv");
    FAIL() << "segment 1e300 was accepted";
  } catch (const shake::config::InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.substr(m.find_last_of('/') + 1),
              "segment_1e300.csv:4: segment: '1e300' is not a Welch segment length (an integer "
              "in [2, 1048576])");
  }
  const std::vector<double> f{0.0, 10.0, 20.0};
  EXPECT_EQ(load_error(frf_text("# segment: 4096.5\n", f, 1.0)),
            "bad.csv:1: segment: '4096.5' is not a Welch segment length (an integer in [2, "
            "1048576])");
}

TEST(IdentifyFrfDegenerate, EveryHeaderValueIsRangeChecked) {
  const std::vector<double> f{0.0, 10.0, 20.0};
  EXPECT_EQ(load_error(frf_text("# fs_hz: 1e300\n", f, 1.0)),
            "bad.csv:1: fs_hz: '1e300' is outside [1, 100000]");
  EXPECT_EQ(load_error(frf_text("# fs_hz: 1000\n# band_hz: 0.1 1e300\n", f, 1.0)),
            "bad.csv:2: band_hz: expected two increasing frequencies 'LO HI' in [0, fs_hz / 2]");
  EXPECT_EQ(load_error(frf_text("# fs_hz: 30\n", f, 1.0)),
            "bad.csv:5:1: f_hz: frequency 20 Hz is above Nyquist (fs_hz / 2 = 15 Hz)");
  EXPECT_EQ(load_error(frf_text("# fs_hz: 1000\n# fs_hz: 500\n", f, 1.0)),
            "bad.csv:2: fs_hz: '# fs_hz:' is given twice (lines 1 and 2)");
}

}  // namespace
}  // namespace identify_frf_degenerate_test
