// The reference against the rig's measured noise floor, per channel, in the control band.
//
// A run's relative RMSE cannot fall below the noise's RMS over the reference's: noise the
// iteration cannot cancel (it differs from run to run) stays in every response. A channel
// whose reference is within a few times its noise (a Chi-Chi record scaled down put Z at
// 0.0038 g RMS against 0.0004 g of noise: 10.5 %) cannot reach the tolerance whatever the
// method, and the campaign says so before it plays.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "config/rig_config.hpp"
#include "control/identify/noise_floor.hpp"
#include "control/reference/reference.hpp"

namespace shake::control {

/// The noise floor (Welch PSD, the rig's identification settings) of a quiet record of the
/// rig's channels (samples x channels, g): a campaign's noise run.
NoiseFloor noise_floor_of(const config::RigConfig& rig, const Eigen::MatrixXd& quiet_g);

struct ChannelNoise {
  std::string channel;
  double noise_rms_g = 0.0;      ///< the noise run's RMS in the band (its PSD integrated)
  double reference_rms_g = 0.0;  ///< the reference's RMS over the whole record
  /// The relative RMSE the noise alone leaves: noise_rms_g / reference_rms_g (inf: a quiet
  /// reference, whose error is counted against the loudest channel instead).
  [[nodiscard]] double floor_rel() const;
};

/// Per channel of `reference` (the floor must have the same channels).
std::vector<ChannelNoise> noise_against_reference(const NoiseFloor& floor,
                                                  const Reference& reference,
                                                  const std::array<double, 2>& band_hz);

/// One line per channel whose noise alone leaves more than `share` of relative RMSE (quiet
/// channels, reference RMS 0, are not warned of).
std::vector<std::string> noise_warnings(const std::vector<ChannelNoise>& channels, double share);

/// The share noise_warnings uses in campaigns: half the 10 % of a typical acceptance, so
/// that a warned channel cannot reach 5 %.
inline constexpr double kNoiseWarnShare = 0.05;

}  // namespace shake::control
