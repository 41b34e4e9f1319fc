// Drive iteration on time signals: the campaign object the daemon's learning thread drives.
//
// It wraps the spectral core (spectral_iteration.hpp) with the run's FFT (plans made once) and
// the pre-run limit check. Per run:
//
//   const RunPlan& plan = it.next_run();      // kind, iteration k, drive d(t), limit report
//   if (!plan.refused) { play plan.drive; it.record_response(c); }
//
// Traditional: control runs D_0, D_1, ... Adaptive: control run D_0, then per iteration a
// learning run Dh_k and a control run D_k+1. A drive whose predicted peaks exceed a limit is
// refused (plan.refused, plan.limits names channel, quantity and margin) or, when
// iteration.scale_to_limits is set, scaled down as a whole to fit; the core is told the scale.
#pragma once

#include <optional>
#include <string>

#include "config/rig_config.hpp"
#include "control/iterate/drive_limits.hpp"
#include "control/iterate/spectral_iteration.hpp"
#include "control/signal/fft.hpp"
#include "control/signal/spectra.hpp"

namespace shake::control {
class FileSeal;
}

namespace shake::control::iterate {

struct RunPlan {
  RunKind kind = RunKind::Control;
  int iteration = 0;   ///< k of D_k (control) or Dh_k (learning)
  TimeSignals drive;   ///< samples x channels, m (rad for rotations), as it is to be played
  LimitReport limits;  ///< of the unscaled drive
  double scale = 1.0;  ///< applied to the drive (< 1 only with scale_to_limits)
  /// Per channel, the constant taken off the drive so that it starts and ends at the table's
  /// rest position (zero), m: the in-band lines of a circular drive sum to the same value at
  /// both ends, rarely zero (6.65 mm on a Chi-Chi X record). A constant is the DC line alone,
  /// which no method iterates and which moves no acceleration: the response is unchanged.
  Eigen::VectorXd rest_offset_m;
  bool refused = false;  ///< a limit is exceeded and scaling was not asked for
  std::string refusal;   ///< why, naming run, channel, quantity and margin
};

class DriveIterator {
 public:
  /// reference: samples x channels in g (conditioned and padded); j0: channels x channels per
  /// line of the run's real FFT (samples / 2 + 1 lines), zero outside the band; noise_floor:
  /// expected |FFT| of a run's background noise per channel and line, or empty.
  DriveIterator(const config::RigConfig& rig, const TimeSignals& reference, const LineMatrices& j0,
                const Spectra& noise_floor = {});

  /// The next run; computed once and kept until record_response.
  const RunPlan& next_run();
  /// The response (samples x channels, g) of the run next_run() planned. Throws
  /// std::logic_error when no run is planned or it was refused, std::invalid_argument on a
  /// wrong shape or non-finite samples (nothing changes then).
  void record_response(const TimeSignals& response);

  /// The operator's choice for the next runs: scale a drive that exceeds a limit down to fit
  /// (true) or refuse it (false). Re-plans the pending run.
  void set_scale_to_limits(bool scale);

  /// Level-up: a fresh iterator for the next level takes over `lower`'s drive (times ratio)
  /// and model (SpectralIteration::carry_from).
  void carry_from(const DriveIterator& lower, double ratio) {
    core_.carry_from(lower.core_, ratio);
    plan_.reset();
  }

  [[nodiscard]] const SpectralIteration& core() const { return core_; }
  [[nodiscard]] RunKind next_kind() const { return core_.next_kind(); }
  [[nodiscard]] int iteration() const { return core_.iteration(); }
  [[nodiscard]] int table_runs() const { return core_.table_runs(); }
  [[nodiscard]] const Eigen::VectorXcd& alpha() const { return core_.alpha(); }
  [[nodiscard]] const LineMatrices& impedance() const { return core_.impedance(); }
  [[nodiscard]] const LineFlags& frozen() const { return core_.frozen(); }
  [[nodiscard]] Eigen::Index samples() const { return fft_.samples(); }

  /// Atomic write of the campaign state (state_file.hpp: HDF5, sealed with `seal` if given).
  void save_state(const std::string& path, const FileSeal* seal = nullptr) const;
  /// Resumes from a file written for the same reference and method; throws config::InputError
  /// naming the file and the mismatch, and leaves the iterator unchanged then.
  /// An HDF5 state must carry `seal` when one is given.
  void load_state(const std::string& path, const FileSeal* seal = nullptr);

 private:
  RealFft fft_;
  DriveLimits limits_;
  config::IterationConfig settings_;
  SpectralIteration core_;
  std::optional<RunPlan> plan_;
  Spectra scratch_;
};

}  // namespace shake::control::iterate
