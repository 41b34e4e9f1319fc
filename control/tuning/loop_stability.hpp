// Is the servo loop stable with these gains, and by how much? The linearised loop of each
// table, sampled as the servo thread runs it, and the gain margin of its feedback.
//
// Plant per table (about mid-stroke and at rest, the platform alone: at the frequencies where
// the loop can ring, ~100 Hz, a specimen on its bearings decouples from the platform):
//     M q''     = J^T A pL - c J^T J q'                          rigid platform, 6 DOF
//     xv''      = wv^2 (u - xv) - 2 zeta wv xv'                  each servo valve's spool
//     pL'       = (2 beta / V0) (Kq sqrt(Ps) xv - A J q' - Cl pL) each actuator's load pressure
// with V0 = Vhose + A s/2 per chamber, Kq = Qrated / sqrt(dp_rated) (plant_sim/orifice.hpp),
// c the friction as at rest (viscous plus the slope Fc / vs of the smoothed Coulomb term: the
// hold, where `set` may change gains), discretised exactly over one tick with the command held
// (zero-order hold). Without the Coulomb slope the oil column is almost undamped and every
// position loop without acceleration feedback sits on the edge (radius 1.001-1.009 for the
// shipped kp alone): moving tables get that damping only from the acceleration feedback.
// Controller, as ServoController::estimate/control compute it each tick (reference at rest):
//     v_k  = av v_k-1 + (1 - av) (q_k - q_k-1) / dt                filtered differentiator
//     af_k = aa af_k-1 + (1 - aa) q''_k                             low-passed acceleration
//     u_k  = J (-kp q_k - kv v_k - ka af_k) - k_fb N pL_k
// The closed loop is stable when every eigenvalue of its one-tick map lies inside the unit
// circle. Its gain margin is the largest factor by which all feedback gains (kp, kv, ka, k_fb)
// may be multiplied together with the loop still stable; feed-forward does not enter it.
// Not in the model: the valve's flow-pressure coefficient and saturation, the specimen. So the margin is that of the small-signal loop the drives ride on;
// large drives can ring a loop whose margin here is thin (the shipped x loop rang at ka 0.018).
#pragma once

#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/servo/servo_controller.hpp"

namespace shake::control::tuning {

struct TableStability {
  std::string table;
  double spectral_radius = 0;  ///< of the closed loop's one-tick map; < 1 is stable
  double gain_margin = 0;      ///< largest common factor on the feedback gains still stable
  double ringing_hz = 0;       ///< frequency of the least damped eigenvalue
  bool margin_at_least = false;  ///< the search stopped at its bound: the margin is more
};

struct LoopStability {
  std::vector<TableStability> tables;
  [[nodiscard]] bool stable() const;
  [[nodiscard]] double gain_margin() const;  ///< the smallest of the tables'
  /// "T1: radius 0.998, gain margin 1.6 (least damped 104 Hz); T2: ..."
  [[nodiscard]] std::string describe() const;
};

/// The loop of every table of `rig` with `gains` (non-RT: eigenvalues of ~50 x 50 matrices,
/// about 1 ms each). The margin is searched up to `up_to`: a loop still stable there reports
/// `up_to` with margin_at_least (two eigenvalue problems a table, what `set` needs).
LoopStability analyse_loop(const config::RigConfig& rig, const servo::ServoGains& gains,
                           double up_to = 100.0);

}  // namespace shake::control::tuning
