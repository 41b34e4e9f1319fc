#include "control/identify/frf_model_error.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <numbers>
#include <vector>

#include "config/diagnostic.hpp"
#include "control/identify/impedance.hpp"

namespace shake::control {
namespace {

void require(bool ok, const std::string& file, const std::string& key, const std::string& what) {
  if (!ok) throw config::InputError(config::Diagnostic{file, 0, 0, key, what});
}

bool same_grid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index l = 0; l < a.size(); ++l)
    if (std::abs(a[l] - b[l]) > 1e-9 * std::max(1.0, std::abs(a[l]))) return false;
  return true;
}

}  // namespace

ModelError model_error(const Frf& actual, const Frf& model, const ModelErrorOptions& options,
                       const std::string& actual_name, const std::string& model_name) {
  require(actual.outputs == model.outputs, model_name, "outputs",
          "its outputs differ from those of " + actual_name);
  require(actual.inputs == model.inputs, model_name, "inputs",
          "its inputs differ from those of " + actual_name);
  require(
      same_grid(actual.f_hz, model.f_hz), model_name, "f_hz",
      "its frequency lines differ from those of " + actual_name + " (same fs and segment needed)");

  std::vector<Eigen::Index> lines;
  for (Eigen::Index l = 0; l < actual.f_hz.size(); ++l)
    if (actual.f_hz[l] >= options.band_hz[0] && actual.f_hz[l] <= options.band_hz[1])
      lines.push_back(l);
  require(!lines.empty(), actual_name, "f_hz", "no line lies in the compared band");

  const LineMatrices j0 = regularised_inverse(model.h, options.rcond, options.band_hz, model.f_hz);
  const auto n = static_cast<Eigen::Index>(lines.size());
  ModelError out;
  out.alpha = options.alpha;
  for (Eigen::VectorXd* v :
       {&out.f_hz, &out.max_phase_deg, &out.min_gain, &out.max_gain, &out.radius, &out.norm})
    v->resize(n);
  const Eigen::Index m = actual.h.rows();
  const Eigen::MatrixXcd identity = Eigen::MatrixXcd::Identity(m, m);
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> eigen(m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index l = lines[static_cast<std::size_t>(i)];
    const Eigen::MatrixXcd e = actual.h[l] * j0[l];
    eigen.compute(e, /*computeEigenvectors=*/false);
    const Eigen::VectorXcd& lambda = eigen.eigenvalues();
    out.f_hz[i] = actual.f_hz[l];
    out.max_phase_deg[i] = lambda.array().arg().abs().maxCoeff() * 180.0 / std::numbers::pi;
    out.min_gain[i] = lambda.array().abs().minCoeff();
    out.max_gain[i] = lambda.array().abs().maxCoeff();
    out.radius[i] = (1.0 - options.alpha * lambda.array()).abs().maxCoeff();
    const Eigen::MatrixXcd step = identity - options.alpha * e;
    out.norm[i] = Eigen::JacobiSVD<Eigen::MatrixXcd>(step).singularValues()[0];
  }
  return out;
}

}  // namespace shake::control
