// The time-domain iterator on a circular linear model of the rig: d(t) -> FFT -> H(f) -> c(t).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>
#include <vector>

#include "config/diagnostic.hpp"
#include "config/load.hpp"
#include "control/iterate/drive_iterator.hpp"
#include "control/metrics/tracking_error.hpp"
#include "control/signal/fft.hpp"
#include "support/shipped_rig.hpp"

namespace shake::control::iterate::iterate_drive_iterator_test {
namespace {

constexpr Eigen::Index kSamples = 4096;
constexpr Eigen::Index kChannels = 6;
constexpr Eigen::Index kLines = kSamples / 2 + 1;
constexpr double kFs = 1000.0;
constexpr double kG = 9.80665;

bool in_band(Eigen::Index l) {
  const double f = line_frequency_hz(l, kSamples, kFs);
  return f >= 2.0 && f <= 20.0;
}

/// Displacement drive (m) -> table acceleration (g): -(2 pi f)^2 / g times a servo loop with a
/// 15 Hz lag per channel and 10 % coupling of the two tables' X channels through the specimen.
LineMatrices rig_frf() {
  LineMatrices h(kChannels, kChannels, kLines);
  for (Eigen::Index l = 0; l < kLines; ++l) {
    const double f = line_frequency_hz(l, kSamples, kFs);
    const double w = 2.0 * std::numbers::pi * f;
    Eigen::MatrixXcd loop = Eigen::MatrixXcd::Identity(kChannels, kChannels) / cplx(1.0, f / 15.0);
    loop(0, 3) = loop(3, 0) = 0.1 * loop(0, 0);
    h[l] = (-w * w / kG) * loop;
  }
  return h;
}

/// J0 = (H^-1) * model_error in the band, zero outside it.
LineMatrices impedance(const LineMatrices& h, cplx model_error) {
  LineMatrices j(kChannels, kChannels, kLines);
  for (Eigen::Index l = 0; l < kLines; ++l) {
    if (in_band(l)) j[l] = h[l].eval().inverse() * model_error;
  }
  return j;
}

/// A band-limited random reference, about 0.05 g RMS per channel.
TimeSignals reference(RealFft& fft, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Spectra r = Spectra::Zero(kChannels, kLines);
  for (Eigen::Index l = 0; l < kLines; ++l) {
    if (!in_band(l)) continue;
    for (Eigen::Index c = 0; c < kChannels; ++c) r(c, l) = cplx(g(rng), g(rng));
  }
  TimeSignals x;
  fft.inverse(r, x);
  for (Eigen::Index c = 0; c < kChannels; ++c) {
    x.col(c) *= 0.05 / std::sqrt(x.col(c).squaredNorm() / static_cast<double>(kSamples));
  }
  return x;
}

struct CircularRig {
  LineMatrices h = rig_frf();
  RealFft fft{kSamples, kChannels};
  TimeSignals respond(const TimeSignals& drive) {
    Spectra d;
    fft.forward(drive, d);
    for (Eigen::Index l = 0; l < kLines; ++l) d.col(l) = (h[l] * d.col(l)).eval();
    TimeSignals c;
    fft.inverse(d, c);
    return c;
  }
};

using test::shipped_rig;

double worst_relative_rmse(const TimeSignals& r, const TimeSignals& c) {
  double worst = 0.0;
  for (Eigen::Index ch = 0; ch < r.cols(); ++ch) {
    worst = std::max(worst, metrics::tracking_error(r.col(ch), c.col(ch)).rmse_rel);
  }
  return worst;
}

const cplx k150 = std::polar(0.5, 150.0 * std::numbers::pi / 180.0);

TEST(IterateDriveIterator, AdaptiveConvergesThroughTheFftDespiteA150DegreeError) {
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 1);
  config::RigConfig cfg = shipped_rig();
  cfg.iteration.method = config::IterationMethod::Adaptive;  // the shipped rigs say secant
  cfg.iteration.max_alpha = 2.5;
  DriveIterator it(cfg, r, impedance(rig.h, k150));
  const RunKind expected[] = {RunKind::Control, RunKind::Learning, RunKind::Control,
                              RunKind::Learning, RunKind::Control};
  const int expected_k[] = {0, 0, 1, 1, 2};
  TimeSignals c;
  for (int run = 0; run < 5; ++run) {
    const RunPlan& plan = it.next_run();
    ASSERT_FALSE(plan.refused) << plan.refusal;
    EXPECT_EQ(plan.kind, expected[run]);
    EXPECT_EQ(plan.iteration, expected_k[run]);
    c = rig.respond(plan.drive);
    it.record_response(c);
  }
  EXPECT_EQ(it.table_runs(), 5);
  EXPECT_LT(worst_relative_rmse(r, c), 1e-8);
}

TEST(IterateDriveIterator, SecantConvergesThroughTheFftDespiteA150DegreeErrorInTwoRuns) {
  // The same error on every line, G = 0.5 e^150deg I: a first full step of E0 would grow it by
  // |1 - 0.5 e^150deg| = 1.45. D0's run against rest measures that gain, the first step
  // inverts it, and the second run is at round-off.
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 1);
  config::RigConfig cfg = shipped_rig();
  cfg.iteration.method = config::IterationMethod::Secant;
  DriveIterator it(cfg, r, impedance(rig.h, k150));
  TimeSignals c;
  std::vector<double> worst;
  for (int run = 0; run < 3; ++run) {
    const RunPlan& plan = it.next_run();
    ASSERT_FALSE(plan.refused) << plan.refusal;
    EXPECT_EQ(plan.kind, RunKind::Control);
    EXPECT_EQ(plan.iteration, run);
    c = rig.respond(plan.drive);
    it.record_response(c);
    worst.push_back(worst_relative_rmse(r, c));
  }
  EXPECT_EQ(it.table_runs(), 3);
  EXPECT_GT(worst[0], 1.0);
  EXPECT_LT(worst[1], 1e-6);
  EXPECT_LT(worst[2], 1e-6);
}

TEST(IterateDriveIterator, EveryDriveStartsAndEndsAtRestWithTheResponseUnchanged) {
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 3);
  for (const auto method : {config::IterationMethod::Adaptive, config::IterationMethod::Secant,
                            config::IterationMethod::Traditional}) {
    config::RigConfig cfg = shipped_rig();
    cfg.iteration.method = method;
    DriveIterator it(cfg, r, impedance(rig.h, cplx(0.8, 0.1)));
    double moved = 0.0;
    for (int run = 0; run < 4; ++run) {
      const RunPlan& plan = it.next_run();
      ASSERT_FALSE(plan.refused) << plan.refusal;
      const double peak = plan.drive.cwiseAbs().maxCoeff();
      moved = std::max(moved, plan.rest_offset_m.cwiseAbs().maxCoeff() / peak);
      for (Eigen::Index c = 0; c < kChannels; ++c) {
        EXPECT_LT(std::abs(plan.drive(0, c)), 0.01 * peak) << "run " << run << " channel " << c;
        EXPECT_LT(std::abs(plan.drive(kSamples - 1, c)), 0.01 * peak)
            << "run " << run << " channel " << c;
      }
      // The offset is the DC line alone: the rig's response to it is nil.
      TimeSignals offset = TimeSignals::Zero(kSamples, kChannels);
      offset.rowwise() += plan.rest_offset_m.transpose();
      EXPECT_LT(rig.respond(offset).cwiseAbs().maxCoeff(), 1e-12);
      it.record_response(rig.respond(plan.drive));
    }
    EXPECT_GT(moved, 0.05) << "the ends of these drives were off rest before the offset";
  }
}

TEST(IterateDriveIterator, TraditionalDivergesOnTheSameError) {
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 2);
  config::RigConfig cfg = shipped_rig();
  cfg.iteration.method = config::IterationMethod::Traditional;
  cfg.iteration.gain = 0.2;
  DriveIterator it(cfg, r, impedance(rig.h, k150));
  double previous = 0.0;
  for (int run = 0; run < 4; ++run) {
    const RunPlan& plan = it.next_run();
    ASSERT_EQ(plan.kind, RunKind::Control);
    const TimeSignals c = rig.respond(plan.drive);
    it.record_response(c);
    const double e = worst_relative_rmse(r, c);
    if (run > 0) {
      EXPECT_GT(e, previous);
    }
    previous = e;
  }
}

TEST(IterateDriveIterator, ADriveBeyondTheLimitsIsRefusedOrScaled) {
  CircularRig rig;
  const TimeSignals r = 40.0 * reference(rig.fft, 3);  // 2 g RMS: beyond the rig
  config::RigConfig cfg = shipped_rig();
  {
    DriveIterator it(cfg, r, impedance(rig.h, 1.0));
    const RunPlan& plan = it.next_run();
    EXPECT_TRUE(plan.refused);
    EXPECT_NE(plan.refusal.find("control run 0 refused"), std::string::npos) << plan.refusal;
    EXPECT_NE(plan.refusal.find("acceleration"), std::string::npos) << plan.refusal;
    EXPECT_THROW(it.record_response(rig.respond(plan.drive)), std::logic_error);
    EXPECT_EQ(it.table_runs(), 0);
    it.set_scale_to_limits(true);  // the operator asks for scaling: the same run re-planned
    EXPECT_FALSE(it.next_run().refused);
    EXPECT_LT(it.next_run().scale, 1.0);
  }
  cfg.iteration.scale_to_limits = true;
  DriveIterator it(cfg, r, impedance(rig.h, 1.0));
  const RunPlan& plan = it.next_run();
  ASSERT_FALSE(plan.refused);
  EXPECT_LT(plan.scale, 1.0);
  EXPECT_NEAR(plan.scale, plan.limits.fit_scale, 1e-8);
  EXPECT_TRUE(DriveLimits(cfg).check(plan.drive).ok());
  const double scale = plan.scale;
  it.record_response(rig.respond(plan.drive));
  // The core knows what was really played: D_0 = scale * J0 R.
  RealFft fft(kSamples, kChannels);
  TimeSignals played;
  fft.inverse(it.core().drive(), played);
  TimeSignals unscaled;
  fft.inverse(SpectralIteration(it.core().reference(), impedance(rig.h, 1.0), cfg.iteration)
                  .planned_drive(),
              unscaled);
  EXPECT_LT((played - scale * unscaled).norm(), 1e-9 * played.norm());
}

TEST(IterateDriveIterator, SavedCampaignResumesInANewIterator) {
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 4);
  const config::RigConfig cfg = shipped_rig();
  const LineMatrices j0 = impedance(rig.h, std::polar(0.8, 0.7));
  DriveIterator first(cfg, r, j0);
  for (int run = 0; run < 3; ++run) first.record_response(rig.respond(first.next_run().drive));
  const std::string path =
      (std::filesystem::path(SHAKE_BINARY_DIR) / "test_iterate_drive_iterator_state.bin").string();
  first.save_state(path);

  DriveIterator second(cfg, r, j0);
  second.load_state(path);
  EXPECT_EQ(second.table_runs(), 3);
  EXPECT_EQ(second.next_kind(), first.next_kind());
  EXPECT_LT((second.next_run().drive - first.next_run().drive).norm(),
            1e-12 * first.next_run().drive.norm());

  DriveIterator other(cfg, reference(rig.fft, 5), j0);
  try {
    other.load_state(path);
    FAIL() << "a state for another reference was accepted";
  } catch (const config::InputError& e) {
    EXPECT_EQ(e.diagnostics()[0].key, "reference");
    EXPECT_EQ(e.diagnostics()[0].file, path);
  }
  EXPECT_EQ(other.table_runs(), 0);
}

TEST(IterateDriveIterator, BadResponsesChangeNothing) {
  CircularRig rig;
  const TimeSignals r = reference(rig.fft, 6);
  DriveIterator it(shipped_rig(), r, impedance(rig.h, 1.0));
  EXPECT_THROW(it.record_response(r), std::logic_error);  // nothing planned yet
  TimeSignals c = rig.respond(it.next_run().drive);
  EXPECT_THROW(it.record_response(c.topRows(100)), std::invalid_argument);
  c(10, 2) = std::nan("");
  EXPECT_THROW(it.record_response(c), std::invalid_argument);
  EXPECT_EQ(it.table_runs(), 0);
  it.record_response(rig.respond(it.next_run().drive));
  EXPECT_EQ(it.table_runs(), 1);
}

}  // namespace
}  // namespace shake::control::iterate::iterate_drive_iterator_test
