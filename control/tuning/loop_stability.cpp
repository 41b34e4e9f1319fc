#include "control/tuning/loop_stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <unsupported/Eigen/MatrixFunctions>

#include "config/hydraulic_constants.hpp"
#include "control/servo/table_kinematics.hpp"

namespace shake::control::tuning {
namespace {

using Eigen::MatrixXd;

/// The sampled plant of one table: z_k+1 = Phi z_k + Gamma u_k, and the outputs the servo
/// reads from z (q, q'', pL). State: q (6), q' (6), then per actuator xv, xv', pL in MPa (in
/// Pa the matrix spans 1e-6 to 1e10 and its exponential loses the small entries).
struct SampledPlant {
  MatrixXd phi, gamma;
  MatrixXd out_q, out_a, out_p;  ///< 6 x n, 6 x n, m x n
  MatrixXd jacobian;             ///< m x 6
  MatrixXd internal;             ///< m x m
};

constexpr double kMpa = 1e6;

SampledPlant sample_table(const config::RigConfig& rig, std::size_t t) {
  const auto& table = rig.tables[t];
  const auto k = servo::TableKinematics::from_config(table);
  const int m = k.actuators;
  const int n = 12 + 3 * m;
  const MatrixXd J = k.jacobian;

  const auto& act = rig.actuator;
  const double area = act.area_m2;
  const double beta = rig.hydraulics.bulk_modulus_pa;
  const double wv = 2 * std::numbers::pi * act.valve.natural_frequency_hz;
  const double zeta = act.valve.damping_ratio;
  const double kq =
      config::valve_flow_gain(act.valve) * std::sqrt(rig.hydraulics.supply_pressure_pa);

  const double mass = table.platform.mass_kg;
  const auto& s = table.platform.size_m;
  Eigen::Matrix<double, 6, 1> inv_mass;
  inv_mass << 1 / mass, 1 / mass, 1 / mass, 12 / (mass * (s[1] * s[1] + s[2] * s[2])),
      12 / (mass * (s[0] * s[0] + s[2] * s[2])), 12 / (mass * (s[0] * s[0] + s[1] * s[1]));
  const MatrixXd Minv = inv_mass.asDiagonal();

  MatrixXd A = MatrixXd::Zero(n, n);
  MatrixXd B = MatrixXd::Zero(n, m);
  A.block(0, 6, 6, 6).setIdentity();
  // Friction as at rest, where `set` may change servo gains: viscous plus the slope of the
  // smoothed Coulomb term at zero velocity, Fc / vs (plant_sim/actuator_model.hpp).
  const double damping = act.viscous_friction_nspm + act.coulomb_friction_n / act.friction_smoothing_mps;
  A.block(6, 6, 6, 6) = -damping * Minv * J.transpose() * J;
  for (int i = 0; i < m; ++i) {
    const int x = 12 + 3 * i;  // xv, xv', pL of actuator i
    const double v0 =
        config::mid_stroke_chamber_m3(act, table.actuators[static_cast<std::size_t>(i)].stroke_m);
    const double c = 2 * beta / v0;
    A.block(6, x + 2, 6, 1) = area * kMpa * Minv * J.row(i).transpose();
    A(x, x + 1) = 1;
    A(x + 1, x) = -wv * wv;
    A(x + 1, x + 1) = -2 * zeta * wv;
    B(x + 1, i) = wv * wv;
    A(x + 2, x) = c * kq / kMpa;
    A.block(x + 2, 6, 1, 6) = -c * area / kMpa * J.row(i);
    A(x + 2, x + 2) = -c * act.leakage_m3ps_per_pa;
  }
  // Exact zero-order-hold sampling: exp([[A, B], [0, 0]] dt) = [[Phi, Gamma], [0, I]].
  MatrixXd aug = MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = A / rig.fs_hz;
  aug.topRightCorner(n, m) = B / rig.fs_hz;
  const MatrixXd e = aug.exp();

  SampledPlant p;
  p.phi = e.topLeftCorner(n, n);
  p.gamma = e.topRightCorner(n, m);
  p.out_q = MatrixXd::Zero(6, n);
  p.out_q.leftCols(6).setIdentity();
  p.out_a = A.middleRows(6, 6);  // q'' = A_{q'} z (the command reaches q'' only through xv)
  p.out_p = MatrixXd::Zero(m, n);
  for (int i = 0; i < m; ++i) p.out_p(i, 12 + 3 * i + 2) = kMpa;  // read in Pa
  p.jacobian = J;
  p.internal = k.internal;
  return p;
}

struct Eig {
  double radius = 0;
  double hz = 0;
};

/// The closed loop's one-tick map with the feedback gains scaled by `g`: its largest
/// eigenvalue magnitude and that eigenvalue's frequency.
Eig closed_loop(const SampledPlant& p, const config::RigConfig& rig,
                const servo::ServoGains& gains, double g) {
  const auto n = p.phi.rows();
  const double dt = 1.0 / rig.fs_hz;
  const double av = std::exp(-2 * std::numbers::pi * rig.servo.velocity_filter_hz * dt);
  const double aa = std::exp(-2 * std::numbers::pi * rig.servo.acceleration_filter_hz * dt);
  Eigen::Matrix<double, 6, 1> kp, kv, ka;
  for (int d = 0; d < 6; ++d) {
    kp(d) = g * gains.dof[static_cast<std::size_t>(d)].kp;
    kv(d) = g * gains.dof[static_cast<std::size_t>(d)].kv;
    ka(d) = g * gains.dof[static_cast<std::size_t>(d)].ka;
  }
  // X = [z (n), q_prev (6), v_prev (6), af_prev (6)]
  const Eigen::Index N = n + 18;
  // v_k and af_k as rows over X:
  MatrixXd v_row = MatrixXd::Zero(6, N), af_row = MatrixXd::Zero(6, N);
  v_row.leftCols(n) = (1 - av) / dt * p.out_q;
  v_row.block(0, n, 6, 6) = -(1 - av) / dt * MatrixXd::Identity(6, 6);
  v_row.block(0, n + 6, 6, 6) = av * MatrixXd::Identity(6, 6);
  af_row.leftCols(n) = (1 - aa) * p.out_a;
  af_row.block(0, n + 12, 6, 6) = aa * MatrixXd::Identity(6, 6);
  MatrixXd q_row = MatrixXd::Zero(6, N);
  q_row.leftCols(n) = p.out_q;
  MatrixXd pl_row = MatrixXd::Zero(p.out_p.rows(), N);
  pl_row.leftCols(n) = p.out_p;
  const MatrixXd u_dof =
      -(kp.asDiagonal() * q_row + kv.asDiagonal() * v_row + ka.asDiagonal() * af_row);
  const MatrixXd u = p.jacobian * u_dof - g * gains.force_balance_gain * p.internal * pl_row;

  MatrixXd cl = MatrixXd::Zero(N, N);
  cl.topLeftCorner(n, n) = p.phi;
  cl.topRows(n) += p.gamma * u;
  cl.middleRows(n, 6) = q_row;
  cl.middleRows(n + 6, 6) = v_row;
  cl.middleRows(n + 12, 6) = af_row;

  const Eigen::EigenSolver<MatrixXd> solver(cl, /*computeEigenvectors=*/false);
  Eig worst;
  for (Eigen::Index i = 0; i < solver.eigenvalues().size(); ++i) {
    const std::complex<double> z = solver.eigenvalues()(i);
    const double r = std::abs(z);
    if (r > worst.radius) {
      worst.radius = r;
      worst.hz = std::abs(std::arg(z)) * rig.fs_hz / (2 * std::numbers::pi);
    }
  }
  return worst;
}

// Position integrates flow: with the gains at zero the loop has eigenvalues at 1. Stable means
// strictly inside, by more than round-off.
constexpr double kStable = 1.0 - 1e-9;
constexpr double kMaxMargin = 100.0;

}  // namespace

bool LoopStability::stable() const {
  return std::all_of(tables.begin(), tables.end(),
                     [](const TableStability& t) { return t.spectral_radius < kStable; });
}

double LoopStability::gain_margin() const {
  double m = kMaxMargin;
  for (const auto& t : tables) m = std::min(m, t.gain_margin);
  return m;
}

std::string LoopStability::describe() const {
  std::ostringstream s;
  s.precision(4);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const auto& t = tables[i];
    s << (i ? "; " : "") << t.table << ": radius " << t.spectral_radius << ", gain margin "
      << (t.margin_at_least ? "at least " : "") << t.gain_margin << " (least damped at "
      << t.ringing_hz << " Hz)";
  }
  return s.str();
}

LoopStability analyse_loop(const config::RigConfig& rig, const servo::ServoGains& gains,
                           double up_to) {
  const auto stable_at = [&](const SampledPlant& plant, double g) {
    return closed_loop(plant, rig, gains, g).radius < kStable;
  };
  LoopStability out;
  for (std::size_t t = 0; t < rig.tables.size(); ++t) {
    const SampledPlant plant = sample_table(rig, t);
    TableStability r;
    r.table = rig.tables[t].name;
    const Eig now = closed_loop(plant, rig, gains, 1.0);
    r.spectral_radius = now.radius;
    r.ringing_hz = now.hz;
    if (now.radius < kStable) {
      double lo = 1.0, hi = up_to;
      if (stable_at(plant, up_to)) {
        lo = up_to;
        r.margin_at_least = true;
      } else {
        // Bracket from below (the loop is stable on [1, margin) for every rig seen), then bisect.
        hi = 1.25;
        while (hi < up_to && stable_at(plant, hi)) {
          lo = hi;
          hi = std::min(up_to, hi * 1.25);
        }
        for (int i = 0; i < 20; ++i) {
          const double mid = 0.5 * (lo + hi);
          (stable_at(plant, mid) ? lo : hi) = mid;
        }
      }
      r.gain_margin = lo;
    }
    out.tables.push_back(r);
  }
  return out;
}

}  // namespace shake::control::tuning
