// The identification drive: RMS, band, mutual incoherence, fades, and the shipped rig's limits.
#include <gtest/gtest.h>

#include <cmath>

#include "config/load.hpp"
#include "control/identify/excitation.hpp"
#include "control/signal/fft.hpp"
#include "control/signal/welch.hpp"
#include "support/shipped_rig.hpp"

namespace identify_excitation_test {
namespace {

using namespace shake::control;

using shake::test::sim_rig;

/// Acceleration (g) of a displacement drive by central differences.
TimeSignals acceleration_g(const TimeSignals& d, double fs, double g) {
  TimeSignals a = TimeSignals::Zero(d.rows(), d.cols());
  a.middleRows(1, d.rows() - 2) =
      (d.bottomRows(d.rows() - 2) - 2.0 * d.middleRows(1, d.rows() - 2) + d.topRows(d.rows() - 2)) *
      (fs * fs / g);
  return a;
}

TEST(IdentifyExcitation, ShippedRigDriveHasTheRmsAndFitsTheLimits) {
  const ExcitationSpec spec = excitation_spec_from_rig(sim_rig());
  const Excitation ex = make_excitation(spec);
  ASSERT_EQ(ex.displacement_m.cols(), 6);
  ASSERT_EQ(ex.displacement_m.rows(), 120000);
  EXPECT_TRUE(ex.notes.empty()) << ex.notes.front();  // no scaling was needed
  const TimeSignals a = acceleration_g(ex.displacement_m, spec.fs_hz, spec.gravity_mps2);
  const auto& lim = sim_rig().limits;
  for (Eigen::Index c = 0; c < 6; ++c) {
    // RMS over the part between the fades is the requested acceleration RMS.
    const auto mid = a.col(c).segment(4000, 112000);
    EXPECT_NEAR(std::sqrt(mid.squaredNorm() / 112000.0), spec.rms_g, 0.05 * spec.rms_g);
    const auto axis = static_cast<std::size_t>(spec.dofs[static_cast<std::size_t>(c)]);
    const DrivePeaks& p = ex.peaks[static_cast<std::size_t>(c)];
    EXPECT_LT(p.displacement_m, lim.displacement_m[axis]);
    EXPECT_LT(p.velocity_mps, lim.velocity_mps[axis]);
    EXPECT_LT(p.acceleration_g, lim.acceleration_g[axis]);
    EXPECT_NEAR(p.acceleration_g, a.col(c).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(ex.displacement_m(0, c), 0.0);  // faded in from rest
  }
}

TEST(IdentifyExcitation, ChannelsAreMutuallyUncorrelatedAndBandLimited) {
  ExcitationSpec spec = excitation_spec_from_rig(sim_rig());
  const Excitation ex = make_excitation(spec);
  const TimeSignals a = acceleration_g(ex.displacement_m, spec.fs_hz, spec.gravity_mps2);
  const CrossSpectra cs = welch_cross_spectra(a, spec.fs_hz, {4096, 0.5});
  double in_band = 0.0, above = 0.0;
  for (Eigen::Index k = 0; k < cs.f_hz.size(); ++k) {
    const double f = cs.f_hz[k];
    const auto s = cs.s[k];
    if (f > 2.0 && f < 19.0) {
      in_band += s(0, 0).real();
      // Coherence between two drives is ~ 1 / segments for independent noise.
      const double g2 = std::norm(s(0, 3)) / (s(0, 0).real() * s(3, 3).real());
      EXPECT_LT(g2, 0.2) << "at " << f << " Hz";
    }
    if (f > 26.0) above += s(0, 0).real();
  }
  EXPECT_LT(above, 1e-6 * in_band);
}

TEST(IdentifyExcitation, SameSeedSameDriveOtherSeedOtherDrive) {
  ExcitationSpec spec = excitation_spec_from_rig(sim_rig());
  spec.duration_s = 20.0;
  const Excitation a = make_excitation(spec), b = make_excitation(spec);
  EXPECT_EQ(a.displacement_m, b.displacement_m);
  spec.seed += 1;
  EXPECT_NE(make_excitation(spec).displacement_m, a.displacement_m);
}

TEST(IdentifyExcitation, AnOversizedRequestIsScaledToTheLimitsWithANote) {
  ExcitationSpec spec = excitation_spec_from_rig(sim_rig());
  spec.duration_s = 20.0;
  spec.rms_g = 1.0;  // peaks of ~4 g, beyond the 1.5 g limit
  const Excitation ex = make_excitation(spec);
  ASSERT_EQ(ex.notes.size(), 6u);
  EXPECT_NE(ex.notes[0].find("channel X1: excitation scaled by"), std::string::npos);
  for (std::size_t c = 0; c < 6; ++c) {
    const auto axis = static_cast<std::size_t>(spec.dofs[c]);
    EXPECT_LE(ex.peaks[c].acceleration_g, 0.8 * spec.limits.acceleration_g[axis] + 1e-12);
  }
}

TEST(IdentifyExcitation, ARotationsChannelHasItsAngularRmsAndStaysWithinTheAngleLimit) {
  // sim-6dof.yaml: twelve channels, the rotations' drives in rad, designed in rad/s^2.
  const auto rig = shake::test::shipped_rig("sim-6dof.yaml");
  ExcitationSpec spec = excitation_spec_from_rig(rig);
  ASSERT_EQ(spec.channels.size(), 12u);
  EXPECT_DOUBLE_EQ(spec.rms_radps2, rig.identification.excitation_rms_radps2);
  const Excitation ex = make_excitation(spec);
  EXPECT_TRUE(ex.notes.empty()) << ex.notes.front();
  const TimeSignals a = acceleration_g(ex.displacement_m, spec.fs_hz, 1.0);  // SI
  for (Eigen::Index c = 0; c < 12; ++c) {
    const bool rotation = shake::config::is_rotation(spec.dofs[static_cast<std::size_t>(c)]);
    const auto mid = a.col(c).segment(4000, 112000);
    const double rms = std::sqrt(mid.squaredNorm() / 112000.0);
    const double want = rotation ? spec.rms_radps2 : spec.rms_g * spec.gravity_mps2;
    EXPECT_NEAR(rms, want, 0.05 * want) << spec.channels[static_cast<std::size_t>(c)];
    const DrivePeaks& p = ex.peaks[static_cast<std::size_t>(c)];
    if (rotation) {
      EXPECT_LT(p.displacement_m, 0.8 * rig.limits.rotation_rad);
      EXPECT_NEAR(p.acceleration_g, a.col(c).cwiseAbs().maxCoeff(), 1e-9) << "in rad/s^2";
    }
  }
  // Too much: scaled to 80 % of the angle limit, with a note.
  spec.duration_s = 20.0;
  spec.rms_radps2 = 5.0;
  const Excitation big = make_excitation(spec);
  ASSERT_EQ(big.notes.size(), 6u);
  EXPECT_NE(big.notes[0].find("channel RX1: excitation scaled by"), std::string::npos);
  EXPECT_NEAR(big.peaks[3].displacement_m, 0.8 * rig.limits.rotation_rad, 1e-12);
}

}  // namespace
}  // namespace identify_excitation_test
