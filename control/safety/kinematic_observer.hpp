// One actuator's LVDT against its own accelerometer: a complementary observer.
//
// Both transducers see the same piston: the accelerometer along the actuator measures the
// second derivative of what the LVDT reads (plant_sim/sensor_model.hpp; on a real rig to the
// accuracy of the linearised geometry and the mounting). Per tick, with a the accelerometer
// (m/s^2, a' its previous reading) and l the LVDT, the acceleration taken as linear between
// the two samples (the rectangle rule lags: 0.2 mm of innovation for 20 mm at 2 Hz):
//     predict  x <- x + v dt + (2 a' + a) dt^2 / 6,   v <- v + (a' + a) dt / 2
//     e = l - x                                        (the innovation: the residual)
//     correct  x <- x + k1 e,   v <- v + k2 e / dt,     k1 = 1 - p^2, k2 = (1 - p)^2
// which puts both poles of the error at p = exp(-w dt), w = 2 pi kinematic_hz. For healthy
// sensors e is noise (the accelerometer's, integrated: about 60 um RMS at 1 Hz for 2 mg white
// noise at 1 kHz). A stuck or zeroed LVDT gives e = minus the motion since, high-passed at w;
// an LVDT bias step makes e jump by the bias, decaying over ~1/w; an accelerometer bias b
// gives e = b / w^2 for as long as it lasts. The velocity estimate fuses both. RT-safe.
#pragma once

namespace shake::control::safety {

class KinematicObserver {
 public:
  void configure(double crossover_hz, double fs_hz);
  /// One tick; returns the innovation. `a_mps2` in m/s^2. \note RT-safe.
  double update(double l_m, double a_mps2) noexcept;
  [[nodiscard]] double innovation() const noexcept { return e_; }
  [[nodiscard]] double velocity() const noexcept { return v_; }
  void reset() noexcept { primed_ = false; }
  /// Starts again at (l, v): after a clipped or missing accelerometer reading, whose
  /// integral would stay in the estimate for seconds.
  void restart(double l_m, double v_mps, double a_mps2) noexcept {
    x_ = l_m;
    v_ = v_mps;
    a_ = a_mps2;
    e_ = 0;
    primed_ = true;
  }

 private:
  double dt_ = 1e-3;
  double k1_ = 0, k2_ = 0;
  double x_ = 0, v_ = 0, e_ = 0, a_ = 0;
  bool primed_ = false;
};

}  // namespace shake::control::safety
