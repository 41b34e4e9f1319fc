// Conditioning: in-band content kept, band limits, similitude time scale, target peaks,
// starting and ending at rest; CSV references and channel maps.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "config/diagnostic.hpp"
#include "control/reference/at2_loader.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"
#include "control/reference/reference_csv.hpp"
#include "control/signal/integrate.hpp"
#include "control/signal/welch.hpp"
#include "signal_test_util.hpp"

namespace reference_conditioning_test {
namespace {

using namespace shake::control;

const std::string kDir = SHAKE_DATA_DIR "/ground_motions";

Record sine_record(double dt, double seconds, double f_hz, double amplitude) {
  Record r;
  r.channel = "X1";
  r.source = "sine";
  r.dt_s = dt;
  const auto n = static_cast<Eigen::Index>(std::llround(seconds / dt));
  r.g = shake::test::sine(n, 1.0 / dt, f_hz, amplitude);
  return r;
}

TEST(ReferenceConditioning, InBandSineSurvivesResamplingAndFilteringUnchanged) {
  ConditioningSpec spec;
  spec.lead_s = 2.0;
  const Conditioned c = condition({sine_record(0.01, 20.0, 2.0, 0.3)}, spec);
  const Reference& ref = c.reference;
  EXPECT_EQ(ref.fs_hz, 1000.0);
  EXPECT_EQ(ref.g.rows(), 2000 + 19991 + 2000);
  // Away from the tapers: the same sine, same phase, same amplitude.
  const Eigen::VectorXd exact = shake::test::sine(19991, 1000.0, 2.0, 0.3);
  const Eigen::Index a = 3000, m = 14000;
  EXPECT_LT((ref.g.col(0).segment(2000 + a, m) - exact.segment(a, m)).cwiseAbs().maxCoeff(), 3e-3);
  EXPECT_EQ(c.channels[0].scale, 1.0);
}

TEST(ReferenceConditioning, ElCentroToTargetPeakBandLimitedAndAtRestAtBothEnds) {
  RecordSet records{to_record(load_at2(kDir + "/elcentro1940_IELC180.AT2"))};
  records[0].channel = "X1";
  ConditioningSpec spec;
  spec.target_peak_g = {0.4};
  spec.lead_s = 1.5;
  const Conditioned c = condition(records, spec);
  const Reference& ref = c.reference;
  EXPECT_NEAR(ref.g.col(0).cwiseAbs().maxCoeff(), 0.4, 1e-12);
  EXPECT_NEAR(c.channels[0].raw_peak_g, 0.3129, 0.5e-4);
  EXPECT_GT(ref.duration_s(), 40.0 + 2.9);
  // Quiet lead-in and lead-out: at rest at the very ends, filter ringing only before the motion.
  EXPECT_LT(std::abs(ref.g(0, 0)), 1e-9);
  EXPECT_LT(std::abs(ref.g(ref.g.rows() - 1, 0)), 1e-9);
  EXPECT_LT(ref.g.col(0).head(1000).cwiseAbs().maxCoeff(), 2e-3 * 0.4);
  EXPECT_LT(ref.g.col(0).tail(1000).cwiseAbs().maxCoeff(), 2e-3 * 0.4);
  // Velocity and displacement back to zero at the end (baseline correction).
  const TimeSignals v = integrate(ref.g * 9.80665, 1e-3);
  const TimeSignals d = integrate(v, 1e-3);
  EXPECT_LT(std::abs(v(v.rows() - 1, 0)), 1e-6);
  EXPECT_LT(std::abs(d(d.rows() - 1, 0)), 1e-6);
  EXPECT_NEAR(c.channels[0].pgv_mps, v.col(0).cwiseAbs().maxCoeff(), 1e-12);
  // Band-limited inside the control band (inside_band): energy above its 20 Hz is negligible.
  const Eigen::MatrixXd psd = welch_psd(ref.g, 1000.0, {16384, 0.5});
  const double df = 1000.0 / 16384.0;
  double total = 0.0, above = 0.0;
  for (Eigen::Index k = 0; k < psd.cols(); ++k) {
    total += psd(0, k);
    if (static_cast<double>(k) * df > 20.0) above += psd(0, k);
  }
  EXPECT_LT(above, 1e-8 * total);
}

TEST(ReferenceConditioning, ARecordReadTenTimesTooFastLosesItsEnergyAndIsWarnedOf) {
  // El Centro as recorded keeps its energy in the 0.1-20 Hz band; with its DT 10 times too
  // small its motion sits at 10 times the frequencies, mostly above the band.
  RecordSet records{to_record(load_at2(kDir + "/elcentro1940_IELC180.AT2"))};
  records[0].channel = "X1";
  ConditioningSpec spec;
  const Conditioned right = condition(records, spec);
  EXPECT_LT(right.channels[0].energy_removed, 0.05) << right.channels[0].energy_removed;
  EXPECT_TRUE(conditioning_warnings(right, spec).empty());

  records[0].dt_s /= 10.0;
  const Conditioned fast = condition(records, spec);
  EXPECT_GT(fast.channels[0].energy_removed, kEnergyRemovedWarnShare);
  const auto warnings = conditioning_warnings(fast, spec);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("X1 (" + records[0].source + "): the conditioning removed ", 0), 0u)
      << warnings[0];
  EXPECT_NE(warnings[0].find("Check the record's DT (0.001 s, 1000 Hz"), std::string::npos)
      << warnings[0];
}

TEST(ReferenceConditioning, TheShareRemovedIsTheEnergyOutsideTheBand) {
  // Closed form: equal sines at 2 Hz (in band) and 60 Hz (above it): half the energy goes.
  Record r = sine_record(0.001, 20.0, 2.0, 0.3);
  r.g += sine_record(0.001, 20.0, 60.0, 0.3).g;
  ConditioningSpec spec;
  spec.taper_s = 0.0;
  const Conditioned c = condition({r}, spec);
  EXPECT_NEAR(c.channels[0].energy_removed, 0.5, 0.02);
}

TEST(ReferenceConditioning, SimilitudeScaleShrinksTimeBySqrtScale) {
  ConditioningSpec spec;
  spec.similitude_scale = 4.0;  // 1:4 specimen: twice as fast
  spec.lead_s = 1.0;
  const Conditioned c = condition({sine_record(0.01, 20.0, 1.0, 0.2)}, spec);
  EXPECT_EQ(c.reference.g.rows(), 1000 + 9996 + 1000);
  // The 1 Hz sine is now 2 Hz: zero crossings every 0.25 s.
  const Eigen::VectorXd exact = shake::test::sine(9996, 1000.0, 2.0, 0.2);
  EXPECT_LT(
      (c.reference.g.col(0).segment(3000, 5000) - exact.segment(2000, 5000)).cwiseAbs().maxCoeff(),
      3e-3);
}

TEST(ReferenceConditioning, ChannelsOfDifferentRatesAndLengthsAlignWithTheirDelays) {
  Record a = sine_record(0.01, 10.0, 3.0, 0.1), b = sine_record(0.005, 8.0, 3.0, 0.1);
  b.channel = "X2";
  b.delay_s = 0.5;
  const Conditioned c = condition({a, b}, ConditioningSpec{});
  EXPECT_EQ(c.reference.channels, (std::vector<std::string>{"X1", "X2"}));
  EXPECT_EQ(c.reference.g.rows(), 1000 + 9991 + 1000);
  // X2 is the same sine started 0.5 s later: X2(t) = X1(t - 0.5) in the middle.
  const Eigen::Index mid = 4000;
  EXPECT_NEAR(c.reference.g(mid, 1), c.reference.g(mid - 500, 0), 3e-3);
}

TEST(ReferenceCsv, ReadsTimeColumnAndWritesItBack) {
  const std::string text = "t_s,X1,Y1\n0,0.1,0.2\n0.005,0.3,0.4\r\n0.01,0.5,0.6\n";
  const RecordSet r = parse_reference_csv(text, "ref.csv");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].channel, "Y1");
  EXPECT_DOUBLE_EQ(r[1].dt_s, 0.005);
  EXPECT_DOUBLE_EQ(r[1].g[2], 0.6);
  const std::string path = (std::filesystem::temp_directory_path() / "shake_dsp_ref.csv").string();
  Reference ref{{"X1", "Y1"}, 200.0, TimeSignals(3, 2)};
  ref.g << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  write_reference_csv(path, ref);
  const RecordSet back = load_reference_csv(path);
  EXPECT_DOUBLE_EQ(back[0].dt_s, 0.005);
  EXPECT_EQ(back[0].g, ref.g.col(0));
  std::filesystem::remove(path);
}

TEST(ReferenceCsv, DocumentedDtReplacesTheTimeColumnAndBadSpacingIsNamed) {
  const RecordSet r = parse_reference_csv("# dt_s: 0.002\nX1\n1\n2\n", "nodt.csv");
  EXPECT_DOUBLE_EQ(r[0].dt_s, 0.002);
  const auto error = [](const std::string& text) {
    try {
      parse_reference_csv(text, "r.csv");
    } catch (const shake::config::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("X1\n1\n2\n"),
            "r.csv:1: t_s: no t_s column: give the sample interval as '# dt_s: ...'");
  EXPECT_EQ(error("t_s,X1\n0,1\n0.01,2\n0.03,3\n0.04,4\n")
                .rfind("r.csv:4: t_s: samples are not uniformly spaced", 0),
            0u);
  EXPECT_EQ(error("t_s,X1\n0,1\n0.01,abc\n"), "r.csv:3:6: X1: 'abc' is not a number");
}

TEST(ReferenceChannelMap, CommandLineArgumentsCarryFileScaleAndDelay) {
  const ChannelSource s = parse_channel_argument("X2=/data/elcentro.AT2*0.8@0.05");
  EXPECT_EQ(s.channel, "X2");
  EXPECT_EQ(s.file, "/data/elcentro.AT2");
  EXPECT_DOUBLE_EQ(s.scale, 0.8);
  EXPECT_DOUBLE_EQ(s.delay_s, 0.05);
  const ChannelSource c = parse_channel_argument("Y1=ref.csv:EW");
  EXPECT_EQ(c.file, "ref.csv");
  EXPECT_EQ(c.column, "EW");
  EXPECT_TRUE(parse_channel_argument("Z2=zero").file.empty());
  EXPECT_THROW(parse_channel_argument("X1"), std::invalid_argument);
  EXPECT_THROW(parse_channel_argument("X1=a.AT2*big"), std::invalid_argument);
}

TEST(ReferenceChannelMap, YamlMapAssemblesSixChannelsRelativeToItsFolder) {
  const auto dir = std::filesystem::temp_directory_path() / "shake_dsp_map";
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(kDir + "/elcentro1940_RSN6_ELC180.AT2", dir / "h1.AT2",
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(kDir + "/elcentro1940_RSN6_ELC-UP.AT2", dir / "up.AT2",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream((dir / "map.yaml").string())
      << "channels:\n  X1: h1.AT2\n  Y1: zero\n  Z1: {file: up.AT2, scale: 0.5}\n"
         "  X2: {file: h1.AT2, delay_s: 0.1}\n  Y2: zero\n  Z2: {file: up.AT2, scale: 0.5}\n";
  const auto sources = load_channel_map((dir / "map.yaml").string());
  ASSERT_EQ(sources.size(), 6u);
  const RecordSet r = assemble_records(sources, {"X1", "Y1", "Z1", "X2", "Y2", "Z2"});
  EXPECT_EQ(r[0].g.size(), 5372);
  EXPECT_EQ(r[2].g.size(), 5378);
  EXPECT_EQ(r[1].g.size(), 5378);  // quiet channel as long as the longest record
  EXPECT_EQ(r[1].g.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(r[2].scale, 0.5);
  EXPECT_DOUBLE_EQ(r[3].delay_s, 0.1);
  EXPECT_THROW(assemble_records(sources, {"X1", "Y1", "Z1", "X2", "Y2", "Z2", "Q"}),
               std::invalid_argument);
  std::ofstream((dir / "bad.yaml").string()) << "channels:\n  X1: {file: h1.AT2, gain: 2}\n";
  try {
    load_channel_map((dir / "bad.yaml").string());
    FAIL();
  } catch (const shake::config::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("channels.X1.gain: unknown key"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace reference_conditioning_test
