// Identification drive: mutually uncorrelated, band-limited random signals, one per channel.
//
// The drive is the DOF displacement command (m), the response an acceleration, so the
// excitation is designed in acceleration and integrated twice in the frequency domain. Its
// acceleration amplitude spectrum, per channel with an independent Gaussian complex spectrum
// (so the channels are uncorrelated), is shaped as
//     |A(f)| ~ B(f) min(1, (f / fc)^2)
// with B the band [lo, hi] with raised-cosine edges (lo/2 below, hi/4 above) and fc the
// corner: flat acceleration above fc, flat displacement below it. A flat acceleration down to
// 0.1 Hz would need metres of stroke (d = a / (2 pi f)^2); the shaping keeps the stroke small
// while every line of the band still gets energy. Each channel is scaled to the requested
// acceleration RMS, D(f) = -A(f) g / (2 pi f)^2, and faded in and out with raised-cosine ramps.
// If a channel's displacement, velocity or acceleration peak exceeds the rig's limit (times
// `limit_margin`), that channel is scaled down to fit and a note says so. A rotation's channel
// is designed the same way in rad/s^2 (its drive in rad), to `rms_radps2`, and is bounded by
// the angle limit (limits.rotation_rad) alone.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/signal/spectra.hpp"

namespace shake::control {

struct ExcitationSpec {
  std::vector<std::string> channels;  ///< drive channel names
  std::vector<config::Dof> dofs;      ///< DOF of each channel (for its limits)
  double fs_hz = 1000.0;
  double duration_s = 120.0;
  std::array<double, 2> band_hz{0.1, 20.0};
  double rms_g = 0.05;      ///< acceleration RMS per translation channel (before the fades)
  double rms_radps2 = 0.3;  ///< angular acceleration RMS per rotation channel
  double fade_s = 2.0;
  double corner_hz = 1.5;  ///< flat displacement below, flat acceleration above
  double gravity_mps2 = 9.80665;
  config::LimitsConfig limits;
  double limit_margin = 0.8;  ///< peaks kept below this fraction of the limits
  std::uint64_t seed = 7;
};

/// Peaks of one channel of a displacement drive (central differences).
struct DrivePeaks {
  double displacement_m = 0.0;  ///< rad for a rotation's channel
  double velocity_mps = 0.0;    ///< rad/s
  double acceleration_g = 0.0;  ///< rad/s^2
};

struct Excitation {
  std::vector<std::string> channels;
  double fs_hz = 0.0;
  TimeSignals displacement_m;      ///< the drive, samples x channels
  std::vector<DrivePeaks> peaks;   ///< per channel, after any scaling to the limits
  std::vector<std::string> notes;  ///< channels scaled down to fit the limits
};

/// The spec of the rig's identification run (channels, band, RMS, duration, fade, seed, limits).
ExcitationSpec excitation_spec_from_rig(const config::RigConfig& rig);

Excitation make_excitation(const ExcitationSpec& spec);

/// Peaks of every channel of a displacement drive at fs.
std::vector<DrivePeaks> drive_peaks(const TimeSignals& displacement_m, double fs_hz,
                                    double gravity_mps2);

}  // namespace shake::control
