// Least-squares residual of one table's redundant sensors, and the sensor error that explains it.
//
// m sensors along the actuators measure l = J q (+ one sensor's error b e_j). The part of l
// that no platform motion explains is the residual r = N l, N = I - J P (table_kinematics.hpp);
// it is zero for consistent readings whatever the table does, and r = b N e_j for a single
// bad sensor j. Since N is a symmetric projector and r lies in its range, the least-squares
// size of such an error is b_j = r_j / N_jj, and the hypothesis fits best for the j with the
// largest |r_j| / sqrt(N_jj) (the GLR test). Sensors whose columns of N are parallel cannot be
// told apart: on the shipped layout N has rank 2, one direction for the 4 vertical actuators
// (l1 - l2 + l3 - l4 = 0: the twist no rigid platform has) and one for the 4 horizontal ones,
// so a bad LVDT is known to within its group of four; `candidates` lists the group. The
// residual is low-passed (parity_filter_hz) against the sensor noise. RT-safe after configure.
#pragma once

#include <cstdint>

#include "control/servo/table_kinematics.hpp"

namespace shake::control::safety {

class ParityCheck {
 public:
  struct Explanation {
    int sensor = -1;               ///< table-local index of the best explanation, -1 if none
    double error = 0;              ///< b of that sensor, in the sensor's unit
    std::uint32_t candidates = 0;  ///< table-local bits of the sensors that fit as well
  };

  /// Non-RT. `alpha`: pole of the residual's low-pass.
  void configure(const servo::TableKinematics& k, double alpha);
  /// One tick of the table's m readings (table-local order). \note RT-safe.
  void update(const double* readings) noexcept;
  [[nodiscard]] Explanation explain() const noexcept;
  /// Whether sensor i has redundancy at all (a table of 6 actuators has none).
  [[nodiscard]] bool redundant(int i) const noexcept { return diag_(i) > kMinDiag; }
  /// The filtered residual of sensor i (table-local).
  [[nodiscard]] double residual(int i) const noexcept { return r_(i); }
  void reset() noexcept { primed_ = false; }

 private:
  static constexpr double kMinDiag = 1e-6;
  static constexpr double kSameFit = 0.98;  ///< candidates fit within 2 % of the best
  servo::NullProjector n_;
  servo::ActuatorVector diag_;
  servo::ActuatorVector r_;
  double alpha_ = 0;
  int m_ = 0;
  bool primed_ = false;
};

}  // namespace shake::control::safety
