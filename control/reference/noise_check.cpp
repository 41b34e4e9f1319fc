#include "control/reference/noise_check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace shake::control {

NoiseFloor noise_floor_of(const config::RigConfig& rig, const Eigen::MatrixXd& quiet_g) {
  WelchOptions w;
  w.segment = rig.identification.segment;
  w.overlap = rig.identification.overlap;
  // A short quiet record still gets a floor: shorten the segment to fit at least 2 of them.
  while (w.segment > 64 && quiet_g.rows() < 2 * w.segment) w.segment /= 2;
  return measure_noise_floor(quiet_g, rig.fs_hz, w, config::channel_names(rig));
}

double ChannelNoise::floor_rel() const {
  return reference_rms_g > 0.0 ? noise_rms_g / reference_rms_g
                               : std::numeric_limits<double>::infinity();
}

std::vector<ChannelNoise> noise_against_reference(const NoiseFloor& floor,
                                                  const Reference& reference,
                                                  const std::array<double, 2>& band_hz) {
  if (floor.channels != reference.channels) {
    throw std::invalid_argument("noise floor and reference have different channels");
  }
  std::vector<ChannelNoise> out;
  const Eigen::Index lines = floor.f_hz.size();
  const double df = lines > 1 ? floor.f_hz(1) - floor.f_hz(0) : 0.0;
  for (std::size_t c = 0; c < reference.channels.size(); ++c) {
    const auto row = static_cast<Eigen::Index>(c);
    double power = 0.0;  // one-sided PSD summed over the band's lines
    for (Eigen::Index l = 0; l < lines; ++l) {
      const double f = floor.f_hz(l);
      if (f >= band_hz[0] && f <= band_hz[1]) power += floor.psd(row, l) * df;
    }
    const auto n = static_cast<double>(std::max<Eigen::Index>(reference.g.rows(), 1));
    out.push_back({reference.channels[c], std::sqrt(std::max(power, 0.0)),
                   std::sqrt(reference.g.col(row).squaredNorm() / n)});
  }
  return out;
}

std::vector<std::string> noise_warnings(const std::vector<ChannelNoise>& channels, double share) {
  std::vector<std::string> out;
  for (const auto& c : channels) {
    if (!(c.reference_rms_g > 0.0) || !(c.floor_rel() > share)) continue;
    char text[360];
    std::snprintf(text, sizeof text,
                  "%s: the reference is %.2g g RMS against %.2g g of measured noise in the "
                  "control band: noise alone leaves %.1f %% relative RMSE, above %.0f %%, and "
                  "no iteration removes it (scale this channel up, or judge it against its "
                  "floor)",
                  c.channel.c_str(), c.reference_rms_g, c.noise_rms_g, 100.0 * c.floor_rel(),
                  100.0 * share);
    out.emplace_back(text);
  }
  return out;
}

}  // namespace shake::control
