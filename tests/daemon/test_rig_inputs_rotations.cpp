// A reference for a rig whose channels include rotations (config/sim-6dof.yaml): their CSV
// columns hold rad/s^2 whatever `# unit:` says of the translations, and an AT2 record, a
// translation's acceleration, cannot drive one.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/core/rig_inputs.hpp"
#include "support/shipped_rig.hpp"

namespace shake::daemon::rig_inputs_rotations_test {
namespace {

namespace fs = std::filesystem;

class RigInputsRotations : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shake-rotations-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Every channel a sine of its own amplitude c + 1 (in the file's numbers), at `dt_s`.
  std::string write_csv(const std::string& unit_line, double dt_s, int samples) {
    const fs::path path = dir_ / "ref.csv";
    std::ofstream out(path);
    out << unit_line << "t_s";
    for (const auto& c : rig_.channels) out << ',' << c.name;
    out << '\n';
    for (int i = 0; i < samples; ++i) {
      out << i * dt_s;
      for (std::size_t c = 0; c < rig_.channels.size(); ++c) {
        out << ',' << (static_cast<double>(c) + 1.0) * 0.01 * std::sin(2.0 * M_PI * i * dt_s);
      }
      out << '\n';
    }
    return path.string();
  }

  config::RigConfig rig_ = test::shipped_rig("sim-6dof.yaml");
  fs::path dir_;
};

TEST_F(RigInputsRotations, AConditionedCsvKeepsTheRotationsInRadiansPerSecondSquared) {
  // At the rig's rate with its channels: taken as it is, the translations converted to g.
  const std::string path = write_csv("# unit: m/s^2\n", 1.0 / rig_.fs_hz, 4000);
  const LoadedReference loaded = load_rig_reference(rig_, path, std::nullopt);
  ASSERT_FALSE(loaded.conditioned_here);
  const auto& g = loaded.reference.g;
  const Eigen::Index at = 250;  // a quarter period: sin = 1
  for (std::size_t c = 0; c < rig_.channels.size(); ++c) {
    const double in_file = (static_cast<double>(c) + 1.0) * 0.01;
    const double want =
        config::is_rotation(rig_.channels[c].dof) ? in_file : in_file / rig_.gravity_mps2;
    EXPECT_NEAR(g(at, static_cast<Eigen::Index>(c)), want, 1e-9 * in_file) << rig_.channels[c].name;
  }
  EXPECT_NE(loaded.fit_report.find("RX1: peak 0.040 rad/s^2"), std::string::npos)
      << loaded.fit_report;
}

TEST_F(RigInputsRotations,
       ACsvAtAnotherRateIsConditionedWithItsRotationsInRadiansPerSecondSquared) {
  const std::string path = write_csv("# unit: m/s^2\n", 0.002, 6000);
  const LoadedReference loaded = load_rig_reference(rig_, path, std::nullopt);
  ASSERT_TRUE(loaded.conditioned_here);
  const auto& g = loaded.reference.g;
  for (std::size_t c = 0; c < rig_.channels.size(); ++c) {
    const double in_file = (static_cast<double>(c) + 1.0) * 0.01;
    const double want =
        config::is_rotation(rig_.channels[c].dof) ? in_file : in_file / rig_.gravity_mps2;
    // A 1 Hz sine keeps its peak through the resampling and the 0.1-20 Hz band.
    EXPECT_NEAR(g.col(static_cast<Eigen::Index>(c)).cwiseAbs().maxCoeff(), want, 0.03 * want)
        << rig_.channels[c].name;
  }
}

TEST_F(RigInputsRotations, AnAt2RecordCannotDriveARotation) {
  const std::string at2 = std::string(SHAKE_SOURCE_DIR) + "/data/ground_motions/";
  std::string any;
  for (const auto& e : fs::directory_iterator(at2)) {
    if (e.path().extension() == ".AT2") any = e.path().string();
  }
  ASSERT_FALSE(any.empty());
  try {
    (void)load_rig_reference(rig_, any, std::string("RX1"));
    FAIL() << "an AT2 record drove a rotation";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'RX1' is a rotation"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)load_rig_reference(rig_, any, std::string("X1")));
}

}  // namespace
}  // namespace shake::daemon::rig_inputs_rotations_test
