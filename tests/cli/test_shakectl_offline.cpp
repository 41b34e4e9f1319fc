// shakectl's offline groups run as real processes: reference info/build and frf perturb/check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_process.hpp"
#include "support/rpc3_writer.hpp"

namespace shakectl_offline_test {
namespace {

using shake::test::run_process;

const std::string kMotions = SHAKE_DATA_DIR "/ground_motions/";
const std::string kRig = SHAKE_SOURCE_DIR "/config/sim.yaml";

std::string ctl(const std::string& args) {
  return std::string(SHAKECTL) + " " + args;
}

std::string temp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("shakectl_" + name)).string();
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ShakectlDispatch, UnknownGroupAndVerbAreUsageErrors) {
  auto r = run_process(ctl("frobnicate"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown command 'frobnicate'"), std::string::npos) << r.output;
  r = run_process(ctl("stauts"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("did you mean 'status'?"), std::string::npos) << r.output;
  r = run_process(ctl("reference explode"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown verb 'reference explode'"), std::string::npos) << r.output;
  r = run_process(ctl("--help"));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("reference"), std::string::npos);
}

TEST(ShakectlDispatch, HelpAfterAVerbPrintsThatVerbsUsage) {
  // Before: "unknown option '--help'" and the whole group's usage, exit 2.
  auto r = run_process(ctl("frf compare --help"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("usage: shakectl frf compare ACTUAL MODEL", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("[--rows-hz W]"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("perturb"), std::string::npos) << "only compare's usage\n" << r.output;
  r = run_process(ctl("reference build --config x.yaml -h"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind("usage: shakectl reference build --config", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("--similitude-scale"), std::string::npos) << r.output;
}

TEST(ShakectlReference, InfoPrintsNptsDtDurationUnitsAndPeaks) {
  const auto r = run_process(ctl("reference info " + kMotions + "kobe1995_NIS090.AT2 " + kMotions +
                                 "northridge1994_ARL360.at2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("npts 4096, dt 0.01 s, duration 40.960 s, units G, peak 0.503 g"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("npts 2000, dt 0.02 s, duration 40.000 s, units G, peak 0.308 g"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("pgv"), std::string::npos);
}

TEST(ShakectlReference, InfoJsonAndABadFileNamingItsLine) {
  auto r = run_process(ctl("reference info --json " + kMotions + "elcentro1940_RSN6_ELC180.AT2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"npts\": 5372"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"pgd_m\""), std::string::npos) << r.output;
  const std::string bad = temp("bad.AT2");
  std::ofstream(bad) << "T\nE\nUNITS OF G\nNPTS= 4, DT= .01\n0.1 0.2 zap 0.4\n";
  r = run_process(ctl("reference info " + bad));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(bad + ":5:9: 'zap' is not a number"), std::string::npos) << r.output;
}

// An MTS RPC III file (written to the published layout) through info and build as AT2 and CSV
// files go: every channel listed with its units converted; channels mapped by DESC or index.
TEST(ShakectlReference, RpcThreeFilesGoThroughInfoAndBuild) {
  shake::test::Rpc3File f;
  f.channels = {{"X1", "g", {}}, {"Y1", "m/s^2", {}}, {"Z1", "cm/s^2", {}}};
  for (int i = 0; i < 1200; ++i) {
    const double t = i * f.dt_s, taper = std::sin(M_PI * t / 6.0);
    f.channels[0].values.push_back(0.2 * taper * std::sin(2 * M_PI * 2.0 * t));
    f.channels[1].values.push_back(1.0 * taper * std::sin(2 * M_PI * 3.0 * t));
    f.channels[2].values.push_back(100.0 * taper * std::sin(2 * M_PI * 4.0 * t));
  }
  const std::string rsp = temp("run.rsp");
  f.write(rsp);
  auto r = run_process(ctl("reference info " + rsp));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 1200 samples fill 5 frames of 256: 1280 per channel, as the file stores them. The peaks
  // in g: 0.2 g, 1 m/s^2 and 100 cm/s^2 under the sine taper at the sampled crests (0.998,
  // 0.998 and 0.997 of them).
  EXPECT_NE(r.output.find(rsp + ":1 [X1]: npts 1280, dt 0.005 s (200 Hz), duration 6.400 s, "
                                "units g, scale "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(", peak 0.200 g; after conditioning"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":2 [Y1]: npts 1280, dt 0.005 s (200 Hz), duration 6.400 s, units "
                          "m/s^2"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find(", peak 0.102 g; after"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(":3 [Z1]: npts 1280, dt 0.005 s (200 Hz), duration 6.400 s, units "
                          "cm/s^2"),
            std::string::npos)
      << r.output;
  const std::string out = temp("from_rsp.csv");
  std::filesystem::remove(out);
  r = run_process(ctl("reference build --config " + kRig + " --channel X1=" + rsp +
                      " --channel Y1=" + rsp + " --channel Z1=" + rsp + " --channel X2=" + rsp +
                      ":1@0.05 --channel Y2=" + rsp + ":Y1 --channel Z2=zero --out " + out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + out + ": 6 channels"), std::string::npos) << r.output;
  r = run_process(
      ctl("reference build --config " + kRig + " --channel X1=" + rsp + ":4 --out " + out));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(
      r.output.find(rsp + ": DESC.CHAN_n: no channel '4'; the file has channels 1-3 [X1 Y1 Z1]"),
      std::string::npos)
      << r.output;
  const std::string bytes = f.bytes();
  std::ofstream(rsp, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), 3172);  // the header and 100 bytes
  r = run_process(ctl("reference info " + rsp));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(rsp + ": FRAMES: at byte 3172: truncated data"), std::string::npos)
      << r.output;
}

// A file as nCode writes one (no DATA_TYPE; a force, an acceleration and a displacement): info
// lists every channel in its unit, build takes the acceleration and refuses the force by name.
TEST(ShakectlReference, AnRpcThreeFileWithForcesAndDisplacementsGivesItsAccelerations) {
  shake::test::Rpc3File f;
  f.dt_s = 0.004;
  f.with_data_type = false;
  f.channels = {{"Force", "N", {}}, {"Accel X", "m/s^2", {}}, {"Disp", "mm", {}}};
  for (int i = 0; i < 2500; ++i) {
    const double t = i * f.dt_s, taper = std::sin(M_PI * t / 10.0);
    f.channels[0].values.push_back(8000.0 * taper * std::sin(2 * M_PI * 1.0 * t));
    f.channels[1].values.push_back(2.0 * taper * std::sin(2 * M_PI * 2.0 * t));
    f.channels[2].values.push_back(30.0 * taper * std::sin(2 * M_PI * 0.5 * t));
  }
  const std::string rsp = temp("ncode.rsp");
  f.write(rsp);
  auto r = run_process(ctl("reference info " + rsp + " --json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(r.output);
  ASSERT_EQ(info.size(), 3u);
  EXPECT_EQ(info[0]["units"], "N");
  EXPECT_EQ(info[0]["acceleration"], false);
  EXPECT_NEAR(info[0]["max"].get<double>(), 8000.0, 50.0) << "in N, under the taper";
  EXPECT_EQ(info[1]["acceleration"], true);
  EXPECT_NEAR(info[1]["peak_g"].get<double>(), 2.0 / 9.80665, 2e-3);
  EXPECT_DOUBLE_EQ(info[2]["rate_hz"].get<double>(), 250.0);
  r = run_process(ctl("reference info " + rsp));
  EXPECT_NE(r.output.find(":1 [Force]: npts 2560, dt 0.004 s (250 Hz), duration 10.240 s, units "
                          "N, scale "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("; not an acceleration: not a reference"), std::string::npos) << r.output;
  const std::string out = temp("from_ncode.csv");
  std::filesystem::remove(out);
  r = run_process(ctl("reference build --config " + kRig + " --channel X1=" + rsp +
                      ":2 --channel Y1=zero --channel Z1=zero --channel X2=zero "
                      "--channel Y2=zero --channel Z2=zero --out " +
                      out));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  r = run_process(ctl("reference build --config " + kRig + " --channel X1=" + rsp + ":1 --out " +
                      out + ".force"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(rsp + ": UNITS.CHAN_1: channel 1 (Force) is in 'N', not an "
                                "acceleration"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(out + ".force"));
}

TEST(ShakectlReference, BuildSyntheticWritesASixChannelReferenceThatFits) {
  const std::string out = temp("synthetic.csv");
  const auto r =
      run_process(ctl("reference build --config " + kRig + " --synthetic --seed 42 --out " + out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("X1: peak 0.400 g"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + out + ": 6 channels"), std::string::npos) << r.output;
  const std::string text = read(out);
  EXPECT_EQ(text.rfind("t_s,X1,Y1,Z1,X2,Y2,Z2\n", 0), 0u);
  std::filesystem::remove(out);
}

TEST(ShakectlReference, BuildRefusesOptionsOutsideTheirRangeAndWritesNothing) {
  // The trial: --amplitude-scale 1e308 printed a 3e307 g peak, --peak-g -1 was ignored.
  const std::string out = temp("refused.csv");
  std::filesystem::remove(out);
  const std::pair<const char*, const char*> cases[] = {
      {"--amplitude-scale 1e308", "--amplitude-scale must be in (0, 100], got 1e+308"},
      {"--peak-g -1", "--peak-g must be in (0, 20], got -1"},
      {"--peak X1=-2", "a peak in (0, 20] g"},
      {"--lead-s -3", "--lead-s must be in [0, 60], got -3"},
      {"--taper-s 1e9", "--taper-s must be in [0, 60]"}};
  for (const auto& [option, says] : cases) {
    const auto r = run_process(
        ctl("reference build --config " + kRig + " --synthetic --out " + out + " " + option));
    EXPECT_EQ(r.exit_code, 2) << option << ": " << r.output;
    EXPECT_NE(r.output.find(says), std::string::npos) << option << ": " << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << option;
  }
}

TEST(ShakectlReference, BuildFromAt2FilesThatDoNotFitSaysWhatWouldAndWritesNothing) {
  const std::string out = temp("toolarge.csv");
  std::filesystem::remove(out);
  std::string channels;
  for (const char* ch : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"})
    channels +=
        std::string(" --channel ") + ch + "=" + kMotions + "lomaprieta1989_RSN753_CLS000.AT2";
  const auto r = run_process(
      ctl("reference build --config " + kRig + channels + " --peak-g 1.2 --out " + out));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("does NOT fit"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fits with every channel scaled by"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing written"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // --force: written as asked, so success (before: written, and exit 1).
  const auto forced = run_process(
      ctl("reference build --config " + kRig + channels + " --peak-g 1.2 --force --out " + out));
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(forced.output.find("does NOT fit"), std::string::npos) << forced.output;
  EXPECT_TRUE(std::filesystem::exists(out));
}

// Before: "fits with a peak of 0.301 g", then "0 % over" when followed; a high-pass at 0.60 Hz
// where 0.14 Hz fits; a peak per channel that broke the ratio of the components. The advice
// followed exactly as printed fits, and its high-pass is the lowest at 0.01 Hz.
TEST(ShakectlReference, TheAdviceFollowedAsPrintedFits) {
  const std::string out = temp("advised.csv");
  std::string channels;
  const std::map<std::string, std::string> files = {
      {"X1", "elcentro1940_RSN6_ELC180.AT2"},     {"Y1", "elcentro1940_RSN6_ELC270.AT2"},
      {"Z1", "elcentro1940_RSN6_ELC-UP.AT2"},     {"X2", "elcentro1940_RSN6_ELC180.AT2@0.1"},
      {"Y2", "elcentro1940_RSN6_ELC270.AT2@0.1"}, {"Z2", "elcentro1940_RSN6_ELC-UP.AT2@0.1"}};
  for (const auto& [ch, file] : files) channels += " --channel " + ch + "=" + kMotions + file;
  const std::string build = ctl("reference build --config " + kRig + channels + " --out " + out);
  std::filesystem::remove(out);
  const auto r = run_process(build);
  ASSERT_EQ(r.exit_code, 1) << r.output;  // Y1 and Y2 need 0.157 m of the 0.100 m stroke
  const auto number_after = [&](const std::string& key) {
    const auto at = r.output.find(key);
    if (at == std::string::npos) return std::string();
    const std::string rest = r.output.substr(at + key.size());
    return rest.substr(0, rest.find_first_not_of("0123456789."));
  };
  const std::string scale = number_after("--amplitude-scale ");
  const std::string corner = number_after("--band ");
  ASSERT_FALSE(scale.empty() || corner.empty()) << r.output;
  const auto scaled = run_process(build + " --amplitude-scale " + scale);
  EXPECT_EQ(scaled.exit_code, 0) << scaled.output;
  const auto filtered = run_process(build + " --band " + corner + ":20");
  EXPECT_EQ(filtered.exit_code, 0) << filtered.output;
  char lower[16];
  std::snprintf(lower, sizeof lower, "%.2f", std::stod(corner) - 0.01);
  const auto below = run_process(build + " --band " + lower + ":20");
  EXPECT_EQ(below.exit_code, 1) << "0.01 Hz lower does not fit\n" << below.output;
  EXPECT_LT(std::stod(corner), 0.3) << "the record's own 0.1 Hz band nearly fits";
}

TEST(ShakectlReference, AWindowTrimsToTheStrongMotionAndSaysWhatItSaves) {
  const std::string out = temp("windowed.csv");
  std::string channels;
  for (const char* ch : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"})
    channels += std::string(" --channel ") + ch + "=" + kMotions + "elcentro1940_RSN6_ELC180.AT2";
  const std::string build =
      ctl("reference build --config " + kRig + channels + " --peak-g 0.2 --out " + out);
  const auto whole = run_process(build);
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const auto rows = [&] {
    const std::string text = read(out);
    return std::count(text.begin(), text.end(), '\n');
  };
  const auto whole_rows = rows();
  const auto arias = run_process(build + " --window arias:5:95");
  ASSERT_EQ(arias.exit_code, 0) << arias.output;
  EXPECT_NE(arias.output.find("window Arias 5-95 %: "), std::string::npos) << arias.output;
  EXPECT_NE(arias.output.find("saves "), std::string::npos) << arias.output;
  EXPECT_LT(rows(), whole_rows * 6 / 10) << "El Centro's D5-95 is under half of its 53.7 s";
  const auto given = run_process(build + " --window 2:10");
  ASSERT_EQ(given.exit_code, 0) << given.output;
  // 2 - 10 s and 1 s of taper each side: 1 - 11 s of the record, both end samples kept.
  EXPECT_NE(given.output.find("keeps 10.01 s"), std::string::npos) << given.output;
  const auto bad = run_process(build + " --window 10:2");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--window '10:2': expected START:END"), std::string::npos)
      << bad.output;
}

TEST(ShakectlReference, ASimilitudeBelowOneIsRefusedWithoutForceAndSaid) {
  // Before: `--scale 0.47` stretched time 1.46 times without a word (displacement 0.354 m).
  const std::string out = temp("stretched.csv");
  std::filesystem::remove(out);
  std::string channels;
  for (const char* ch : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"})
    channels += std::string(" --channel ") + ch + "=" + kMotions + "kobe1995_NIS090.AT2";
  for (const char* option : {"--scale", "--similitude-scale"}) {
    const auto r = run_process(ctl("reference build --config " + kRig + channels + " " + option +
                                   " 0.47 --peak-g 0.1 --out " + out));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("--similitude-scale 0.47 is a similitude (a 1:S model, time / "
                            "sqrt(S)): below 1 it stretches time 1.46 times"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << option;
  }
  const auto forced =
      run_process(ctl("reference build --config " + kRig + channels +
                      " --similitude-scale 0.47 --peak-g 0.1 --force --out " + out));
  EXPECT_NE(forced.output.find("similitude 1:0.47: time x 1.459"), std::string::npos)
      << forced.output;
}

TEST(ShakectlReference, AChannelGivenTwiceIsAnError) {
  // Before: the first X1= won and the second was dropped without a word.
  std::string channels;
  for (const char* ch : {"X1", "Y1", "Z1", "X2", "Y2", "Z2", "X1"})
    channels += std::string(" --channel ") + ch + "=" + kMotions + "kobe1995_NIS090.AT2";
  const auto r = run_process(
      ctl("reference build --config " + kRig + channels + " --out " + temp("twice.csv")));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--channel X1 is given twice"), std::string::npos) << r.output;
}

TEST(ShakectlReference, BuildNamesAMissingChannel) {
  const auto r = run_process(ctl("reference build --config " + kRig + " --channel X1=" + kMotions +
                                 "kobe1995_NIS090.AT2 --out " + temp("x.csv")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("channel Y1 has no source"), std::string::npos) << r.output;
}

/// A one-channel FRF file on 4 lines (0, 10, 250, 500 Hz), H = 1 except `h10` at 10 Hz.
void write_one_channel_frf(const std::string& path, const std::string& channel = "X1",
                           const std::string& h10 = "1,0") {
  const std::string c = channel;
  std::ofstream(path) << "# fs_hz: 1000\n# segment: 4\n# band_hz: 0.1 20\n# outputs: " << c
                      << "\n# inputs: " << c << "\nf_hz,H_" << c << "_" << c << "_re,H_" << c << "_"
                      << c << "_im,coh_" << c << "\n0,1,0,1\n10," << h10
                      << ",1\n250,1,0,1\n500,1,0,1\n";
}

TEST(ShakectlResults, AQuietChannelShowsItsAbsoluteErrorAndTheCoherenceWarningsShow) {
  // A zero reference has no relative error (the metrics give 0): before, it showed "0.0 %"
  // beside driven channels of 5 % while its absolute error was half of theirs.
  const auto dir = std::filesystem::path(::testing::TempDir()) / "quiet-campaign";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "summary.json") << R"J({"schema": "shaketable.campaign.v1",
    "channels": ["X1", "Z1"], "method": "adaptive", "result": "completed",
    "frf": {"source": "identified", "path": "frf.csv"},
    "identification_warnings": ["output Z1: multiple coherence below 0.8 on 12 of 200 lines in 0.1-20 Hz (between 0.1 and 0.4 Hz; worst 0.612 at 0.2 Hz)"],
    "iterations": [{"k": 0, "table_runs": 1, "rmse_abs_g": [0.02, 0.01], "rmse_rel": [0.05, 0.0]},
                   {"k": 1, "table_runs": 2, "rmse_abs_g": [0.004, 0.00123], "rmse_rel": [0.0123, 0.0]}]})J";
  const auto r = run_process(std::string(SHAKECTL) + " results show " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("coherence warning: output Z1: multiple coherence below 0.8"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("   0          1       5.0  0.0100 g"), std::string::npos) << r.output;
  // g with 3 significant digits: before, "0.0012 g" for 0.00123 g.
  EXPECT_NE(r.output.find("   1          2       1.2 0.00123 g"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("0.0 "), std::string::npos) << "never 0 % for a quiet channel\n"
                                                      << r.output;
}

// What the band-limited RMSE hides (issue 25: a 0.462 g peak against a 0.379 g target behind
// 0.9 % in band): the last run's broadband RMSE, peak error and response-spectrum check.
TEST(ShakectlResults, TheLastRunsMetricsBeyondTheBandAreShown) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "beyond-band";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "summary.json") << R"J({"schema": "shaketable.campaign.v1",
    "channels": ["X1", "Z1"], "method": "secant", "result": "completed",
    "frf": {"source": "identified", "path": "frf.csv"},
    "iterations": [{"k": 0, "table_runs": 1, "rmse_abs_g": [0.002, 0.001], "rmse_rel": [0.009, 0.02],
                    "rmse_rel_broadband": [0.031, 0.044], "peak_err_rel": [0.219, -0.05],
                    "psa_share_outside_10pct": [0.12, 0.0]}]})J";
  const auto r = run_process(std::string(SHAKECTL) + " results show " + dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("last run (k = 0), beyond the control band:"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("broadband relative RMSE, %                 +3.1     +4.4"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("peak against the reference's, %           +21.9     -5.0"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("PSA (5 %) periods outside +-10 %, %       +12.0     +0.0"),
            std::string::npos)
      << r.output;
}

TEST(ShakectlFrf, PerturbRotatesThePhaseAndCheckComparesWithTheRig) {
  const std::string in = temp("frf_in.csv"), out = temp("frf_out.csv");
  write_one_channel_frf(in);
  auto r = run_process(
      ctl("frf perturb " + in + " " + out + " --phase-deg 90 --band 5:100 --gain-db 0"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string text = read(out);
  // At 10 Hz (inside the band) 1 + 0i became 0 + 1i; at 250 Hz it is untouched.
  EXPECT_NE(text.find("\n10,6.123233995736766e-17,1,1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\n250,1,0,1\n"), std::string::npos) << text;
  r = run_process(ctl("frf check " + out + " --config " + kRig));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("outputs [X1] differ from the rig's channels [X1 Y1 Z1 X2 Y2 Z2]"),
            std::string::npos)
      << r.output;
  r = run_process(ctl("frf perturb " + in + " " + out + " --band 5:100"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("needs --phase-deg and --band"), std::string::npos) << r.output;
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}

TEST(ShakectlFrf, CompareSaysWhetherTraditionalIterationConvergesOnTheModel) {
  // One channel, H = 1 at every line; the model is H rotated by 60 or 120 degrees, so the
  // error H J0 = exp(-j phase) and traditional alpha 0.1 moves the error by
  // |1 - 0.1 exp(-j phase)|: 0.954 at 60 degrees (converges, ln 10 / -ln 0.954 = 49
  // iterations a decade), 1.054 at 120 (diverges).
  const std::string actual = temp("frf_actual.csv"), model = temp("frf_model.csv");
  const std::string lines = temp("frf_lines.csv");
  write_one_channel_frf(actual);
  auto r = run_process(
      ctl("frf perturb " + actual + " " + model + " --phase-deg 60 --band 5:100 --edge-hz 1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_process(ctl("frf compare " + actual + " " + model + " --out " + lines));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("traditional alpha 0.1, 0.1-20 Hz, 1 lines"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("converges on every line: slowest radius 0.954 at 10.00 Hz (about 49 "
                          "iterations per decade of error); largest phase error 60.0 deg"),
            std::string::npos)
      << r.output;
  EXPECT_NE(read(lines).find("f_hz,max_phase_deg,min_gain,max_gain,radius,norm\n10,60"),
            std::string::npos)
      << read(lines);

  r = run_process(
      ctl("frf perturb " + actual + " " + model + " --phase-deg 120 --band 5:100 --edge-hz 1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_process(ctl("frf compare " + actual + " " + model + " --band 0:300"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("diverges on 1 of 3 lines: worst radius 1.054 at 10.00 Hz"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("(beyond 90 deg no alpha > 0 converges there)"), std::string::npos);
  // A model with a zero line: rcond drops it from J0, so that line is never corrected.
  write_one_channel_frf(model, "X1", "0,0");
  r = run_process(ctl("frf compare " + actual + " " + model + " --band 0:300"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("does not converge on 1 of 3 lines: rcond 0.001 leaves a direction"),
            std::string::npos)
      << r.output;

  // A gain of 0 judges nothing: a usage error.
  r = run_process(ctl("frf compare " + actual + " " + model + " --gain 0"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("needs --gain > 0"), std::string::npos) << r.output;

  // FRFs of other channels cannot be compared: the message names the model file.
  write_one_channel_frf(model, "Y1");
  r = run_process(ctl("frf compare " + actual + " " + model));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(model + ": outputs: its outputs differ from those of " + actual),
            std::string::npos)
      << r.output;
  for (const auto& f : {actual, model, lines}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace shakectl_offline_test
