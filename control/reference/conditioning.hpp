// Conditioning of raw records into a reference the rig can play (DESIGN.md data flow):
//
//   1. scale (Record::scale), mean and linear trend removed (baseline.hpp)
//   2. similitude time scaling of a 1:S specimen: dt' = dt / sqrt(S) (Froude, accelerations
//      unchanged)
//   3. band-limited resampling to fs (windowed sinc, resample.hpp)
//   4. cosine taper of `taper_s` at both ends of the motion
//   5. wave-passage delay (Record::delay_s) and lead-in/lead-out of `lead_s` quiet, every
//      channel padded to the longest
//   6. zero-phase band-pass to the control band (band_pass.hpp), its raised-cosine edges
//      inside [lo, hi] (inside_band): the iteration corrects the drive on the control band's
//      lines only, so reference content outside it could never be reproduced
//   7. lead regions ramped to 0 at the very ends (filter ringing), then baseline
//      correction: velocity and displacement end at zero, no displacement drift
//   8. scaling to a target peak per channel (g)
// The result is accelerations in g, samples x channels at fs, starting and ending at rest.
// Before any work, condition() refuses a spec out of range (std::invalid_argument) and a
// record outside record_bounds.hpp (config::InputError naming its source), including an
// output longer than kMaxRecordSamples: no input can make it allocate or run without bound.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "control/reference/reference.hpp"
#include "control/signal/band_pass.hpp"

namespace shake::control {

struct ConditioningSpec {
  double fs_hz = 1000.0;
  std::array<double, 2> band_hz{0.1, 20.0};
  double similitude_scale = 1.0;      ///< S of a 1:S specimen; time shrinks by sqrt(S)
  std::vector<double> target_peak_g;  ///< per record; empty or <= 0: keep the peak
  double taper_s = 1.0;
  double lead_s = 1.0;  ///< quiet before and after (>= 1 s recommended)
};

/// The band-pass of step 6: flat on [lo + lo/2, 0.9 hi], nothing outside [lo, hi].
BandPassSpec inside_band(const std::array<double, 2>& band_hz);

/// A channel whose conditioning removed more than this share of its record's energy (after
/// the baseline) lost much of its motion: a wrong DT (a record read 10 times too fast puts
/// its motion above the band) or a band that leaves the record's content out.
inline constexpr double kEnergyRemovedWarnShare = 0.2;

struct ChannelSummary {
  std::string channel;
  std::string source;       ///< the record's file
  double dt_s = 0.0;        ///< the record's sample interval
  double raw_peak_g = 0.0;  ///< as loaded (times Record::scale)
  double peak_g = 0.0;      ///< after conditioning
  double scale = 1.0;       ///< factor of step 8
  double pgv_mps = 0.0;     ///< by integration of the conditioned record
  double pgd_m = 0.0;
  /// Share of the record's energy (integral of a^2 dt after its mean and trend, on the
  /// similitude's time) that resampling, taper and band-pass removed, in [0, 1].
  double energy_removed = 0.0;
};

struct Conditioned {
  Reference reference;
  std::vector<ChannelSummary> channels;
};

Conditioned condition(const RecordSet& records, const ConditioningSpec& spec);

/// One line per channel whose conditioning removed more than kEnergyRemovedWarnShare of its
/// energy, naming the channel, its file, the share, the band and the record's DT.
std::vector<std::string> conditioning_warnings(const Conditioned& c, const ConditioningSpec& spec);

/// Peak |v| (m/s) and |d| (m) of every channel of an acceleration reference (g), by the
/// trapezoidal rule from rest.
std::vector<std::array<double, 2>> peak_velocity_displacement(const Reference& reference,
                                                              double gravity_mps2 = 9.80665);

}  // namespace shake::control
