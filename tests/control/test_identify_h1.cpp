// H1 on a known 6 x 6 MIMO system: H recovered within 1 % where the coherence is high,
// coherence falling where noise is added, and the coherence gate reporting it.
#include <gtest/gtest.h>

#include "control/identify/coherence_gate.hpp"
#include "control/identify/h1_estimator.hpp"
#include "control/identify/noise_floor.hpp"
#include "control/signal/band_pass.hpp"
#include "mimo_test_system.hpp"
#include "signal_test_util.hpp"

namespace identify_h1_test {
namespace {

using namespace shake::control;
using shake::test::MimoSystem;
using shake::test::white_noise;

const std::vector<std::string> kNames{"X1", "Y1", "Z1", "X2", "Y2", "Z2"};

H1Spec spec() {
  H1Spec s;
  s.inputs = s.outputs = kNames;
  s.fs_hz = 1000.0;
  s.welch = {4096, 0.5};
  s.band_hz = {0.5, 100.0};
  return s;
}

struct Identified {
  MimoSystem system{1000.0};
  Frf frf;
};

Identified identify(double noise_sigma, bool band_noise_on_y2) {
  Identified out;
  const TimeSignals x = white_noise(120000, 6, 21);
  TimeSignals y = out.system.respond(x) + white_noise(120000, 6, 22, noise_sigma);
  if (band_noise_on_y2) {
    const TimeSignals noise =
        band_pass(white_noise(120000, 1, 23, 3.0), 1000.0, {30.0, 60.0, 1.0, 1.0});
    y.col(1) += noise.col(0);
  }
  out.frf = estimate_h1(x, y, spec());
  return out;
}

TEST(IdentifyH1, RecoversAKnownCoupledSystemWithinOnePercentWhereCoherenceIsHigh) {
  const Identified id = identify(1e-5, false);
  int checked = 0;
  double worst = 0.0;
  for (Eigen::Index k = 1; k < id.frf.f_hz.size(); ++k) {
    const double f = id.frf.f_hz[k];
    if (f > id.frf.band_hz[1]) break;  // the identification band, 0.5-100 Hz
    if (id.frf.coherence.col(k).minCoeff() <= 0.99) continue;
    // Per line, the whole 6 x 6 matrix: ||H1 - H|| / ||H|| (Frobenius).
    const Eigen::MatrixXcd exact = id.system.response(f);
    const double error = (id.frf.h[k] - exact).norm() / exact.norm();
    worst = std::max(worst, error);
    EXPECT_LT(error, 0.01) << "at " << f << " Hz, coherence " << id.frf.coherence.col(k).minCoeff();
    ++checked;
  }
  EXPECT_GT(checked, 400);  // leakage alone: the coherence stays high over most lines
  EXPECT_EQ(id.frf.f_hz.size(), 2049);
  EXPECT_EQ(id.frf.segment, 4096);
  RecordProperty("worst_relative_error", std::to_string(worst));
}

TEST(IdentifyH1, CoherenceFallsOnlyWhereNoiseIsAdded) {
  const Identified id = identify(1e-3, true);
  const auto line = [&](double f) { return static_cast<Eigen::Index>(std::lround(f * 4.096)); };
  EXPECT_LT(id.frf.coherence(1, line(45.0)), 0.5);   // output Y1 at 45 Hz: drowned
  EXPECT_GT(id.frf.coherence(1, line(5.0)), 0.99);   // same output, clean band
  EXPECT_GT(id.frf.coherence(0, line(45.0)), 0.99);  // the other outputs are untouched
  EXPECT_GT(id.frf.coherence(5, line(45.0)), 0.99);
  // H1 stays unbiased by output noise: still close at 5 Hz on the noisy output.
  const Eigen::MatrixXcd exact = id.system.response(id.frf.f_hz[line(5.0)]);
  EXPECT_LT((id.frf.h[line(5.0)].row(1) - exact.row(1)).norm(), 0.01 * exact.row(1).norm());
}

TEST(IdentifyH1, CoherenceGateWarnsOrRefusesNamingTheOutputAndBand) {
  const Identified id = identify(1e-3, true);
  const auto warn = check_coherence(id.frf, {0.8, {0.5, 100.0}, false});
  EXPECT_TRUE(warn.passed);
  ASSERT_EQ(warn.findings.size(), 1u) << warn.message();
  // No severity word of its own: the readers add one ("coherence warning: output Y1: ...").
  EXPECT_EQ(warn.findings[0].rfind("output Y1: multiple coherence below 0.8", 0), 0u)
      << warn.message();
  const auto refuse = check_coherence(id.frf, {0.8, {0.5, 100.0}, true});
  EXPECT_FALSE(refuse.passed);
  EXPECT_EQ(refuse.message().rfind("output Y1: multiple coherence below 0.8", 0), 0u);
  // Outside the noisy band the gate is clean.
  EXPECT_TRUE(check_coherence(id.frf, {0.8, {0.5, 20.0}, true}).findings.empty());
}

TEST(IdentifyNoiseFloor, MeasuresTheHeldRecordsPsdAndRms) {
  const TimeSignals quiet = white_noise(120000, 2, 31, 2e-3);
  const NoiseFloor floor = measure_noise_floor(quiet, 1000.0, {4096, 0.5}, {"X1", "Y1"});
  EXPECT_NEAR(floor.rms[0], 2e-3, 2e-3 * 0.02);
  EXPECT_NEAR(floor.psd.row(1).segment(10, 2000).mean(), 4e-6 / 500.0, 4e-6 / 500.0 * 0.05);
  const TimeSignals loud = white_noise(120000, 2, 32, 2e-2);
  const Eigen::MatrixXd snr = signal_to_noise(welch_psd(loud, 1000.0, {4096, 0.5}), floor);
  // (20 mg / 2 mg)^2, with the small bias of a ratio of two 57-segment averages.
  EXPECT_NEAR(snr.row(0).segment(10, 2000).mean(), 100.0, 5.0);
}

}  // namespace
}  // namespace identify_h1_test
