// Writing MTS RPC III time histories (the layout rpc3_loader.hpp reads), for what MTS RPC and
// nCode users load into their tools: `shakectl results export --format rpc3` writes a
// campaign's drive. FLOATING_POINT little-endian (no rounding to int16 counts), frames of
// kRpc3PointsPerFrame, one frame per group, the last frame padded by holding the last sample
// (a drive's last value, not a step to zero); FRAMES gives the frames, so the padded samples
// are part of the file: `padded_samples` says how many.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace shake::control {

inline constexpr int kRpc3PointsPerFrame = 1024;

struct Rpc3Channels {
  std::vector<std::string> names;  ///< DESC.CHAN_n (at most 96 bytes each)
  std::vector<std::string> units;  ///< UNITS.CHAN_n
  double dt_s = 0.0;
  Eigen::MatrixXd values;  ///< samples x channels, in `units`
  /// More header records (TIME_TYPE, a note), after the layout's own.
  std::vector<std::pair<std::string, std::string>> extra;
};

/// Samples per channel the file holds for `samples` given: whole frames.
std::size_t rpc3_padded_samples(std::size_t samples);

/// The file's bytes. Throws std::invalid_argument for no channel or sample, names and units
/// that do not match the columns, a name, unit or record that does not fit its field, or a
/// value that is not finite.
std::string rpc3_bytes(const Rpc3Channels& c);

}  // namespace shake::control
