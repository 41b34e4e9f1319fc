// An actuator's friction from a slow triangle: the force it needs to move at a steady speed,
// going out against coming back over the same strokes.
//
// At a steady piston velocity v the actuator's force (its load pressure times the piston area)
// is what holds the table where it is (gravity, the specimen's and the bearings' stiffness: a
// function of the stroke) plus its friction, Fc sign(v) + c v. A triangle passes every stroke
// in both directions, at two speeds, so a least-squares fit of
//     F = a + b x + Fc sign(v) + c v
// over the samples of steady speed tells the four apart: the stroke terms are the same both
// ways, the Coulomb term flips with the direction, the viscous one grows with the speed. The
// table's inertia is nil there (no acceleration between the rounded corners).
#pragma once

#include <Eigen/Core>
#include <string>

namespace shake::control {

struct FrictionFit {
  double coulomb_n = 0;      ///< Fc
  double viscous_nspm = 0;   ///< c
  double offset_n = 0;       ///< a: the force at mid-stroke at rest (gravity, preload)
  double stiffness_npm = 0;  ///< b: of what the actuator holds, per metre of stroke
  double residual_rms_n = 0;
  Eigen::Index samples = 0;
  /// Why no fit was made ("" when it was): too few samples, one direction or one speed only.
  std::string unfit;
  [[nodiscard]] bool ok() const { return unfit.empty(); }
};

/// Fits F = a + b x + Fc sign(v) + c v to samples of steady speed (stroke x in m, commanded
/// velocity v in m/s, force F in N; one row each). Needs samples in both directions at two
/// speeds at least 1.5 times apart.
FrictionFit fit_friction(const Eigen::VectorXd& stroke_m, const Eigen::VectorXd& velocity_mps,
                         const Eigen::VectorXd& force_n);

}  // namespace shake::control
