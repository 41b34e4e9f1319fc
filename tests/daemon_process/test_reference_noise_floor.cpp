// `shakectl reference build --noise NOISE.h5`: each channel's reference against the rig's
// measured noise floor, and fit advice that keeps every channel above it (issue 25: a record
// scaled by the advice's first option put Z within the noise, and nothing said so).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>

#include "cli/run_process.hpp"
#include "control/io/signal_file.hpp"
#include "control/reference/reference_csv.hpp"

namespace shake::reference_noise_floor_test {
namespace {

namespace fs = std::filesystem;
using test::run_process;

const std::string kRig = SHAKE_SOURCE_DIR "/config/sim.yaml";
const std::string kMotions = SHAKE_SOURCE_DIR "/data/ground_motions/";

class ReferenceNoiseFloor : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shake_noise_floor_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const auto& [ch, file] :
         std::vector<std::pair<std::string, std::string>>{{"X1", "elcentro1940_RSN6_ELC180.AT2"},
                                                          {"Y1", "elcentro1940_RSN6_ELC270.AT2"},
                                                          {"Z1", "elcentro1940_RSN6_ELC-UP.AT2"},
                                                          {"X2", "elcentro1940_RSN6_ELC180.AT2"},
                                                          {"Y2", "elcentro1940_RSN6_ELC270.AT2"},
                                                          {"Z2", "elcentro1940_RSN6_ELC-UP.AT2"}}) {
      build_ += " --channel " + ch + "=" + kMotions + file;
    }
    build_ = std::string(SHAKECTL) + " reference build --config " + kRig + build_ + " --out " +
             (dir_ / "ref.csv").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A noise run of the rig's six channels: white noise whose RMS in 0.1-20 Hz is `band_rms_g`.
  std::string noise_file(double band_rms_g) {
    const Eigen::Index n = 20000;
    std::mt19937 rng(3);
    std::normal_distribution<double> g(0.0, band_rms_g / std::sqrt(19.9 / 500.0));
    Eigen::MatrixXd y(n, 6);
    for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] = g(rng);
    const std::string path = (dir_ / "noise.h5").string();
    control::write_signal_file(path, "noise", {"X1", "Y1", "Z1", "X2", "Y2", "Z2"}, 1000.0,
                               {{"response", "g", control::SampleFormat::Float64, y}});
    return path;
  }
  /// The weakest channel's RMS of the reference as built at full amplitude.
  double weakest_rms() {
    EXPECT_EQ(run_process(build_ + " --force").exit_code, 0);
    const control::RecordSet ref = control::load_reference_csv((dir_ / "ref.csv").string());
    double weakest = 1e9;
    for (const auto& r : ref) {
      weakest = std::min(weakest, std::sqrt(r.g.squaredNorm() / static_cast<double>(r.g.size())));
    }
    return weakest;
  }

  fs::path dir_;
  std::string build_;
};

TEST_F(ReferenceNoiseFloor, TheAdviceThatWouldPutAChannelIntoTheNoisePrefersTheHighPass) {
  // El Centro does not fit the stroke (Y needs 0.157 m of 0.100 m): the advice scales every
  // channel by ~0.6 or high-passes. With noise at 4 % of the weakest channel's RMS, the scale
  // would leave it at ~7 %: the high-pass, which keeps the amplitude, comes first.
  const std::string noise = noise_file(0.04 * weakest_rms());
  const auto r = run_process(build_ + " --noise " + noise);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("noise floor (" + noise + ", 0.1-20 Hz): X1 "), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("warning: "), std::string::npos) << "4 % at full amplitude\n" << r.output;
  EXPECT_NE(r.output.find("fits with a high-pass at "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("which keeps every channel above the noise floor, or with every "
                          "channel scaled by "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("within the measured noise"), std::string::npos) << r.output;

  // Without the noise file, the advice is the same as before: the scale first.
  const auto plain = run_process(build_);
  EXPECT_NE(plain.output.find("fits with every channel scaled by "), std::string::npos)
      << plain.output;
}

TEST_F(ReferenceNoiseFloor, AChannelWithinTheNoiseIsWarnedOfAndAForeignNoiseFileIsRefused) {
  const std::string noise = noise_file(0.2 * weakest_rms());
  const auto r = run_process(build_ + " --force --noise " + noise);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("noise alone leaves "), std::string::npos) << r.output;

  const std::string other = (dir_ / "other.h5").string();
  const Eigen::MatrixXd y = Eigen::MatrixXd::Zero(1000, 1);
  control::write_signal_file(other, "noise", {"X9"}, 1000.0,
                             {{"response", "g", control::SampleFormat::Float64, y}});
  const auto bad = run_process(build_ + " --force --noise " + other);
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find(other +
                            ": response: channels [X9] at 1000 Hz, the rig's [X1 Y1 Z1 X2 Y2 Z2]"),
            std::string::npos)
      << bad.output;
}

}  // namespace
}  // namespace shake::reference_noise_floor_test
