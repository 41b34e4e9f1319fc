// The flexible deck (plant_sim/deck_modes.hpp): its free-free modes against the closed forms of
// a uniform beam, the shapes' mass normalisation and orthogonality to rigid motion, energy
// balance of the whole rig model with the deck on its bearings, and the shipped deck's modes
// in situ (platforms held) inside the 2-12 Hz the issue asks for.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <vector>

#include "plant_sim/deck_modes.hpp"
#include "plant_sim/plant.hpp"
#include "plant_sim/plant_test_support.hpp"

namespace shake::plant::flexible_deck_test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

config::RigConfig flexible_rig() {
  return test::shipped_rig("sim-flexible.yaml");
}

TEST(FlexibleDeck, FreeFreeFrequenciesAreTheBeamsClosedForms) {
  // Euler-Bernoulli free-free: w_n = (beta_n L)^2 sqrt(EI / (mu L^4)), beta L = 4.7300, 7.8532,
  // 10.9956; Saint-Venant torsion, free ends: w_n = n pi / L sqrt(GJ / j).
  const config::SpecimenConfig s = *flexible_rig().specimen;
  const config::FlexibleDeckConfig& f = *s.flexible;
  const DeckModes d = analyse_deck(s);
  const double length = s.size_m[0], mu = s.mass_kg / length;
  const double j = mu * (s.size_m[1] * s.size_m[1] + s.size_m[2] * s.size_m[2]) / 12.0;
  // Linear torsion elements converge from above as 1 + (n pi / elements)^2 / 24 (cubic beam
  // elements far faster): the torsion frequencies must show exactly that discretisation error.
  const double beta_l[] = {4.730041, 7.853205, 10.995608};
  ASSERT_EQ(d.count(), 9);
  for (int m = 0; m < 3; ++m) {
    const double bl2 = beta_l[m] * beta_l[m] / (length * length);
    const double vertical = bl2 * std::sqrt(f.vertical_bending_stiffness_nm2 / mu);
    const double lateral = bl2 * std::sqrt(f.lateral_bending_stiffness_nm2 / mu);
    const double torsion =
        (m + 1) * std::numbers::pi / length * std::sqrt(f.torsional_stiffness_nm2 / j);
    EXPECT_NEAR(d.omega_rps[m] / vertical, 1.0, 2e-4) << "vertical bending " << m + 1;
    EXPECT_NEAR(d.omega_rps[3 + m] / lateral, 1.0, 2e-4) << "lateral bending " << m + 1;
    const double h = (m + 1) * std::numbers::pi / f.elements;
    EXPECT_NEAR(d.omega_rps[6 + m] / torsion, 1.0 + h * h / 24.0, 1e-4) << "torsion " << m + 1;
  }
}

TEST(FlexibleDeck, ShapesAreMassNormalisedAndCarryNoRigidMotion) {
  // Integrated along the deck through DeckModes::at (the interpolation the bearings use):
  // int mu w^2 = 1, int mu w = 0 (no net translation), int mu x w = 0 (no net rotation);
  // torsion: int j psi^2 = 1, int j psi = 0.
  const config::SpecimenConfig s = *flexible_rig().specimen;
  const DeckModes d = analyse_deck(s);
  const double length = s.size_m[0], mu = s.mass_kg / length;
  const double j = mu * (s.size_m[1] * s.size_m[1] + s.size_m[2] * s.size_m[2]) / 12.0;
  const int steps = 4800;
  const double dx = length / steps;
  for (int m = 0; m < d.count(); ++m) {
    double norm = 0, net = 0, moment = 0, scale = 0, moment_scale = 0;
    for (int i = 0; i < steps; ++i) {
      const double x = -0.5 * length + (i + 0.5) * dx;
      const PointModes centre = d.at(Vec3(x, 0, 0));
      const PointModes edge = d.at(Vec3(x, 1.0, 1.0));  // torsion: psi from the edge's motion
      double u = 0, density = mu;
      switch (d.kind[static_cast<std::size_t>(m)]) {
        case DeckModeKind::vertical_bending:
          u = centre(2, m);
          break;
        case DeckModeKind::lateral_bending:
          u = centre(1, m);
          break;
        case DeckModeKind::torsion:
          u = edge(2, m), density = j;
          break;
      }
      norm += density * u * u * dx;
      net += density * u * dx;
      moment += density * x * u * dx;
      scale += density * std::abs(u) * dx;
      moment_scale += density * std::abs(x * u) * dx;
    }
    EXPECT_NEAR(norm, 1.0, 1e-6) << "mode " << m;
    EXPECT_LT(std::abs(net), 1e-6 * scale) << "mode " << m;
    if (d.kind[static_cast<std::size_t>(m)] != DeckModeKind::torsion) {
      EXPECT_LT(std::abs(moment), 1e-6 * moment_scale) << "mode " << m;
    }
  }
}

// The energy of the deck and its bearings with the platforms held: kinetic of the rigid body
// and the modes, strain of the modes and the bearings (the preloads balance gravity exactly).
struct DeckEnergy {
  double stored = 0, dissipation_rate = 0;
};

DeckEnergy deck_energy(const Plant& plant) {
  const RigParams& p = plant.params();
  const Eigen::VectorXd& x = plant.state();
  const int s = p.specimen_body(), n = p.deck_mode_count();
  const Vec6 q = plant.pose(s), v = plant.velocity(s);
  const Eigen::VectorXd eta = x.segment(p.modal_index(), n);
  const Eigen::VectorXd rate = x.segment(p.modal_index() + n, n);
  const RigidBodyParams& body = p.bodies[static_cast<std::size_t>(s)];
  DeckEnergy e;
  e.stored = 0.5 * body.mass_kg * v.head<3>().squaredNorm() +
             0.5 * v.tail<3>().cwiseAbs2().dot(body.inertia_kgm2) + 0.5 * rate.squaredNorm() +
             0.5 * eta.cwiseAbs2().dot(p.deck.omega_rps.cwiseAbs2());
  e.dissipation_rate = 2.0 * (p.deck.zeta.cwiseProduct(p.deck.omega_rps)).dot(rate.cwiseAbs2());
  for (const BearingParams& b : p.bearings) {
    const Vec3 delta = point_motion(q, b.on_specimen) + b.modal * eta;
    const Vec3 speed = point_motion(v, b.on_specimen) + b.modal * rate;
    e.stored += 0.5 * delta.cwiseAbs2().dot(b.stiffness_npm);
    e.dissipation_rate += speed.cwiseAbs2().dot(b.damping_nspm);
  }
  return e;
}

// Releases the deck from a deflected state (each mode and the rigid body displaced) and
// returns the largest |E(t) + dissipated(t) - E(0)| / E(0) over `seconds`, one RK4 step a tick
// at `fs_hz`: RK4 itself loses (w h)^6 / 72 of a mode's energy per step (4e-4 in 1 s for the
// deck's 78 Hz mode at the shipped 3 steps per 1 ms, 1e-7 at 10 kHz), the trapezoid on the
// dissipation rate errs by O(h^2).
double energy_balance_error(config::RigConfig rig, double seconds, double fs_hz = 10000) {
  rig.fs_hz = fs_hz;
  Plant plant(rig, {.initial_supply_pa = 25e6, .hold_platforms = true, .substeps = 1});
  plant.set_supply_target(25e6);
  const RigParams& p = plant.params();
  Eigen::VectorXd x = plant.state();
  for (int m = 0; m < p.deck_mode_count(); ++m) x[p.modal_index() + m] = 2e-3 / (m + 1);
  x[p.body_index(p.specimen_body()) + 2] = 5e-4;
  x[p.body_index(p.specimen_body()) + 6] = 1e-2;
  plant.set_state(x);
  const std::vector<double> null(16, 0.0);
  const DeckEnergy start = deck_energy(plant);
  double dissipated = 0, worst = 0, last_rate = start.dissipation_rate;
  for (int k = 0; k < static_cast<int>(seconds / plant.tick_s()); ++k) {
    plant.step(null);
    const DeckEnergy now = deck_energy(plant);
    dissipated += 0.5 * (last_rate + now.dissipation_rate) * plant.tick_s();  // trapezoid
    last_rate = now.dissipation_rate;
    worst = std::max(worst, std::abs(now.stored + dissipated - start.stored) / start.stored);
  }
  return worst;
}

TEST(FlexibleDeck, EnergyIsConservedWithoutDamping) {
  config::RigConfig rig = flexible_rig();
  rig.specimen->flexible->modal_damping = 0;
  for (auto& set : rig.specimen->table_bearings) set.damping_nspm = {0, 0, 0};
  EXPECT_LT(energy_balance_error(rig, 1.0), 1e-6);
}

TEST(FlexibleDeck, StoredPlusDissipatedEnergyStaysConstant) {
  // With the shipped damping, the energy stored falls; what the modal and bearing dampers
  // took, integrated, makes up the difference; what is left is the trapezoid's O(h^2) (measured
  // 2.6e-4, 6.6e-5, 1.7e-5 at 5, 10, 20 kHz), so halving h must quarter it: a missing or wrong
  // term in the model would stay.
  const double at_10k = energy_balance_error(flexible_rig(), 1.0, 10000);
  const double at_20k = energy_balance_error(flexible_rig(), 1.0, 20000);
  EXPECT_LT(at_10k, 1e-4);
  EXPECT_LT(at_20k, 0.3 * at_10k);
}

// Frequencies (Hz) of the deck's modes in situ, platforms held: eigenvalues of the model's
// state matrix over the specimen and modal states, by central differences of rig_derivative.
struct InSituMode {
  double hz = 0;
  double participation = 0;  ///< share of the eigenvector's modal-coordinate part
  int dominant = -1;         ///< deck mode with the largest share
};

std::vector<InSituMode> in_situ_modes(const config::RigConfig& rig) {
  Plant plant(rig, {.initial_supply_pa = 25e6, .hold_platforms = true});
  const RigParams& p = plant.params();
  const Eigen::VectorXd x0 = plant.state();
  const int n = p.deck_mode_count();
  std::vector<Eigen::Index> idx;
  const Eigen::Index s = p.body_index(p.specimen_body());
  for (int i = 0; i < 6; ++i) idx.push_back(s + i);
  for (int m = 0; m < n; ++m) idx.push_back(p.modal_index() + m);
  const auto dofs = static_cast<Eigen::Index>(idx.size());
  const std::vector<double> null(16, 0.0);
  const std::vector<unsigned char> stuck(16, 0);
  RigInputs in{null, stuck, 25e6};
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * dofs, 2 * dofs);
  a.topRightCorner(dofs, dofs).setIdentity();
  Eigen::VectorXd dp(x0.size()), dm(x0.size());
  for (int half = 0; half < 2; ++half) {  // positions, then rates
    for (Eigen::Index c = 0; c < dofs; ++c) {
      const Eigen::Index col = half == 0 ? idx[static_cast<std::size_t>(c)]
                                         : idx[static_cast<std::size_t>(c)] + (c < 6 ? 6 : n);
      const double h = 1e-7;
      Eigen::VectorXd xp = x0, xm = x0;
      xp[col] += h;
      xm[col] -= h;
      rig_derivative(p, in, xp, dp);
      rig_derivative(p, in, xm, dm);
      for (Eigen::Index r = 0; r < dofs; ++r) {
        const Eigen::Index row = idx[static_cast<std::size_t>(r)] + (r < 6 ? 6 : n);
        a(dofs + r, half * dofs + c) = (dp[row] - dm[row]) / (2 * h);
      }
    }
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(a);
  std::vector<InSituMode> modes;
  for (Eigen::Index k = 0; k < 2 * dofs; ++k) {
    if (es.eigenvalues()[k].imag() <= 0) continue;
    const Eigen::VectorXcd vec = es.eigenvectors().col(k).head(dofs);
    InSituMode mode;
    mode.hz = std::abs(es.eigenvalues()[k]) / kTwoPi;
    // Share of a modal coordinate, with the rigid DOFs scaled to metres at the deck's ends.
    Eigen::VectorXd weight = vec.cwiseAbs();
    weight.segment<3>(3) *= 0.5 * rig.specimen->size_m[0];
    Eigen::Index best = 0;
    weight.tail(n).maxCoeff(&best);
    mode.dominant = static_cast<int>(best);
    mode.participation = weight.tail(n).squaredNorm() / weight.squaredNorm();
    modes.push_back(mode);
  }
  std::sort(modes.begin(), modes.end(), [](auto& l, auto& r) { return l.hz < r.hz; });
  return modes;
}

TEST(FlexibleDeck, ShippedDecksFirstBendingAndTorsionModesAreIn2To12Hz) {
  const config::RigConfig rig = flexible_rig();
  const DeckModes d = analyse_deck(*rig.specimen);
  const std::vector<InSituMode> modes = in_situ_modes(rig);
  double vertical = 0, torsion = 0;
  for (const InSituMode& m : modes) {
    const DeckModeKind kind = d.kind[static_cast<std::size_t>(m.dominant)];
    std::printf("in situ %.2f Hz: deck mode %d (%s), modal share %.2f\n", m.hz, m.dominant,
                kind == DeckModeKind::torsion            ? "torsion"
                : kind == DeckModeKind::vertical_bending ? "vertical bending"
                                                         : "lateral bending",
                m.participation);
    if (m.participation < 0.5) continue;
    if (kind == DeckModeKind::vertical_bending && vertical == 0) vertical = m.hz;
    if (kind == DeckModeKind::torsion && torsion == 0) torsion = m.hz;
  }
  EXPECT_GE(vertical, 2.0);
  EXPECT_LE(vertical, 12.0);
  EXPECT_GE(torsion, 2.0);
  EXPECT_LE(torsion, 12.0);
}

TEST(FlexibleDeck, FreeVibrationRingsAtTheInSituFrequency) {
  // The model as integrated (RK4, substeps) against its own linearisation: release the first
  // vertical bending coordinate and count the ringing of the deck's midspan.
  const config::RigConfig rig = flexible_rig();
  const std::vector<InSituMode> modes = in_situ_modes(rig);
  double expected = 0;
  for (const InSituMode& m : modes) {
    if (m.dominant == 0 && m.participation > 0.5) {
      expected = m.hz;
      break;
    }
  }
  ASSERT_GT(expected, 0);
  Plant plant(rig, {.initial_supply_pa = 25e6, .hold_platforms = true});
  const RigParams& p = plant.params();
  Eigen::VectorXd x = plant.state();
  x[p.modal_index()] = 1e-3;
  plant.set_state(x);
  const std::vector<double> null(16, 0.0);
  std::vector<double> midspan;
  for (int k = 0; k < 2000; ++k) {
    plant.step(null);
    const Eigen::VectorXd eta = plant.state().segment(p.modal_index(), p.deck_mode_count());
    midspan.push_back(plant.pose(p.specimen_body())[2] + (p.deck.at(Vec3::Zero()) * eta)(2));
  }
  EXPECT_NEAR(test::zero_crossing_frequency(midspan, plant.tick_s()), expected, 0.03 * expected);
}

}  // namespace
}  // namespace shake::plant::flexible_deck_test
