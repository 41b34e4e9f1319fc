// The model-error analysis of an FRF against the rig's: closed-form error matrices, the
// convergence verdict of Eq. 13, and located errors for FRFs that cannot be compared.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "config/diagnostic.hpp"
#include "control/identify/frf_model_error.hpp"
#include "control/signal/spectra.hpp"
#include "mimo_test_system.hpp"

namespace identify_model_error_test {
namespace {

using namespace shake::control;
using shake::test::MimoSystem;

constexpr double kDeg = std::numbers::pi / 180.0;

// The coupled 6 x 6 test system's exact FRF on a 1000 Hz / 1024-sample grid.
Frf exact_frf() {
  const MimoSystem system(1000.0);
  Frf frf;
  frf.outputs = frf.inputs = {"X1", "Y1", "Z1", "X2", "Y2", "Z2"};
  frf.fs_hz = 1000.0;
  frf.segment = 1024;
  frf.band_hz = {0.1, 20.0};
  const Eigen::Index lines = 513;
  frf.f_hz.resize(lines);
  frf.h = LineMatrices(6, 6, lines);
  frf.coherence = Eigen::MatrixXd::Ones(6, lines);
  for (Eigen::Index k = 0; k < lines; ++k) {
    frf.f_hz[k] = line_frequency_hz(k, 1024, 1000.0);
    frf.h[k] = system.response(frf.f_hz[k]);
  }
  return frf;
}

// The model whose error is H J0 = E at every line: H0 = E^-1 H.
Frf with_error(const Frf& actual, const Eigen::MatrixXcd& e) {
  Frf model = actual;
  const Eigen::MatrixXcd e_inv = e.inverse();
  for (Eigen::Index k = 0; k < model.h.lines(); ++k) model.h[k] = e_inv * actual.h[k];
  return model;
}

TEST(ModelError, AnExactModelHasNoErrorAndConvergesAtOneMinusAlpha) {
  const Frf h = exact_frf();
  const ModelError m = model_error(h, h, {.alpha = 0.3, .band_hz = {0.5, 20.0}});
  ASSERT_GT(m.f_hz.size(), 0);
  EXPECT_GE(m.f_hz.minCoeff(), 0.5);
  EXPECT_LE(m.f_hz.maxCoeff(), 20.0);
  EXPECT_LT(m.max_phase_deg.maxCoeff(), 1e-6);
  EXPECT_NEAR(m.min_gain.minCoeff(), 1.0, 1e-9);
  EXPECT_NEAR(m.max_gain.maxCoeff(), 1.0, 1e-9);
  EXPECT_NEAR(m.radius.maxCoeff(), 0.7, 1e-9);
  EXPECT_NEAR(m.norm.maxCoeff(), 0.7, 1e-9);
  EXPECT_EQ(m.diverging_lines(), 0);
}

TEST(ModelError, A150DegreeErrorDivergesForEveryAlpha) {
  // H J0 = 0.5 exp(j 150 deg) I: |1 - alpha lambda| > 1 for every alpha in (0, 1].
  const Frf h = exact_frf();
  const cplx lambda = std::polar(0.5, 150.0 * kDeg);
  const Frf model = with_error(h, lambda * Eigen::MatrixXcd::Identity(6, 6));
  for (double alpha : {0.05, 0.1, 0.5, 1.0}) {
    const ModelError m = model_error(h, model, {.alpha = alpha});
    EXPECT_NEAR(m.max_phase_deg.minCoeff(), 150.0, 1e-6);
    EXPECT_NEAR(m.radius.minCoeff(), std::abs(1.0 - alpha * lambda), 1e-9);
    EXPECT_EQ(m.diverging_lines(), m.f_hz.size()) << "alpha " << alpha;
  }
}

TEST(ModelError, An80DegreeErrorConvergesSlowly) {
  // Phase below 90 degrees: small alphas converge, at the closed-form rate.
  const Frf h = exact_frf();
  Eigen::VectorXcd lambda(6);
  lambda << 1.0, std::polar(1.2, 80.0 * kDeg), std::polar(0.4, -30.0 * kDeg), 0.9, 1.1, 1.0;
  const Frf model = with_error(h, lambda.asDiagonal().toDenseMatrix());
  const ModelError m = model_error(h, model, {.alpha = 0.1});
  EXPECT_NEAR(m.max_phase_deg.maxCoeff(), 80.0, 1e-6);
  EXPECT_NEAR(m.min_gain.minCoeff(), 0.4, 1e-9);
  EXPECT_NEAR(m.max_gain.maxCoeff(), 1.2, 1e-9);
  double expected = 0;
  for (const cplx& l : lambda) expected = std::max(expected, std::abs(1.0 - 0.1 * l));
  EXPECT_NEAR(m.radius.maxCoeff(), expected, 1e-9);
  EXPECT_LT(m.radius.maxCoeff(), 1.0);
  EXPECT_EQ(m.diverging_lines(), 0);
  // With alpha 1.8 the 1.2 exp(j 80 deg) eigenvalue overshoots: |1 - 1.8 lambda| > 1.
  EXPECT_EQ(model_error(h, model, {.alpha = 1.8}).diverging_lines(), m.f_hz.size());
}

TEST(ModelError, TheNormConditionIsSufficientNotNecessary) {
  // A non-normal error: both eigenvalues 1 (radius 1 - alpha) but ||I - alpha E|| > 1, so
  // the error may grow for a few iterations before it decays.
  const Frf h = exact_frf();
  Eigen::MatrixXcd e = Eigen::MatrixXcd::Identity(6, 6);
  e(0, 1) = 5.0;
  const ModelError m = model_error(h, with_error(h, e), {.alpha = 0.1});
  // A Jordan block's eigenvalues move by the square root of round-off: 1e-8, not 1e-16.
  EXPECT_NEAR(m.radius.maxCoeff(), 0.9, 1e-6);
  EXPECT_GT(m.norm.minCoeff(), 1.0);
  EXPECT_EQ(m.diverging_lines(), 0);
}

std::string error_of(const Frf& actual, const Frf& model, ModelErrorOptions options = {}) {
  try {
    model_error(actual, model, options, "loaded.csv", "bare.csv");
  } catch (const shake::config::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ModelError, FrfsThatCannotBeComparedAreRefusedNamingTheFile) {
  const Frf h = exact_frf();
  Frf other_channels = h;
  other_channels.outputs[5] = "RZ2";
  EXPECT_NE(error_of(h, other_channels).find("bare.csv: outputs"), std::string::npos)
      << error_of(h, other_channels);
  Frf other_inputs = h;
  other_inputs.inputs[0] = "Q1";
  EXPECT_NE(error_of(h, other_inputs).find("bare.csv: inputs"), std::string::npos);
  Frf other_grid = h;
  other_grid.f_hz *= 2.0;
  EXPECT_NE(error_of(h, other_grid).find("frequency lines differ from those of loaded.csv"),
            std::string::npos)
      << error_of(h, other_grid);
  EXPECT_NE(error_of(h, h, {.band_hz = {600.0, 700.0}}).find("loaded.csv: f_hz: no line"),
            std::string::npos)
      << error_of(h, h, {.band_hz = {600.0, 700.0}});
}

}  // namespace
}  // namespace identify_model_error_test
