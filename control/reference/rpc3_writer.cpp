#include "control/reference/rpc3_writer.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "control/reference/rpc3_layout.hpp"

namespace shake::control {
namespace {

using rpc3::kBlockBytes;
using rpc3::kKeywordBytes;
using rpc3::kRecordBytes;
using rpc3::kValueBytes;

std::string number(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.9E", v);
  return text;
}

void append_le(std::string& out, std::uint32_t bits) {
  for (int b = 0; b < 4; ++b) out += static_cast<char>((bits >> (8 * b)) & 0xFF);
}

}  // namespace

std::size_t rpc3_padded_samples(std::size_t samples) {
  const auto per = static_cast<std::size_t>(kRpc3PointsPerFrame);
  return (samples + per - 1) / per * per;
}

std::string rpc3_bytes(const Rpc3Channels& c) {
  const auto n_channels = static_cast<std::size_t>(c.values.cols());
  const auto n = static_cast<std::size_t>(c.values.rows());
  if (n_channels == 0 || n == 0) throw std::invalid_argument("an RPC III file needs samples");
  if (c.names.size() != n_channels || c.units.size() != n_channels) {
    throw std::invalid_argument("an RPC III file needs a name and a unit per channel");
  }
  if (!c.values.allFinite()) throw std::invalid_argument("a value that is not finite");
  if (!(c.dt_s > 0.0)) throw std::invalid_argument("DELTA_T must be positive");
  const std::size_t padded = rpc3_padded_samples(n);
  std::vector<std::pair<std::string, std::string>> records = {
      {"FORMAT", "BINARY_IEEE_LITTLE_END"},
      {"NUM_HEADER_BLOCKS", ""},
      {"NUM_PARAMS", ""},
      {"FILE_TYPE", "TIME_HISTORY"},
      {"DATA_TYPE", "FLOATING_POINT"},
      {"DELTA_T", number(c.dt_s)},
      {"CHANNELS", std::to_string(n_channels)},
      {"PTS_PER_FRAME", std::to_string(kRpc3PointsPerFrame)},
      {"PTS_PER_GROUP", std::to_string(kRpc3PointsPerFrame)},
      {"FRAMES", std::to_string(padded / static_cast<std::size_t>(kRpc3PointsPerFrame))},
      {"HALF_FRAMES", "0"},
      {"REPEATS", "1"},
      {"BYPASS_FILTER", "0"},
      {"PARTITIONS", "1"},
      {"PART.CHAN_1", "1"},
      {"PART.NCHAN_1", std::to_string(n_channels)}};
  for (std::size_t ch = 0; ch < n_channels; ++ch) {
    const std::string k = std::to_string(ch + 1);
    const auto column = c.values.col(static_cast<Eigen::Index>(ch));
    records.push_back({"DESC.CHAN_" + k, c.names[ch]});
    records.push_back({"UNITS.CHAN_" + k, c.units[ch]});
    records.push_back({"SCALE.CHAN_" + k, number(1.0)});
    records.push_back({"LOWER_LIMIT.CHAN_" + k, number(column.minCoeff())});
    records.push_back({"UPPER_LIMIT.CHAN_" + k, number(column.maxCoeff())});
    records.push_back({"MAP.CHAN_" + k, k});
  }
  records.insert(records.end(), c.extra.begin(), c.extra.end());
  const std::size_t blocks = (records.size() + 3) / 4;
  records[1].second = std::to_string(blocks);
  records[2].second = std::to_string(records.size());
  std::string out(blocks * kBlockBytes, '\0');
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto& [key, value] = records[i];
    if (key.size() > kKeywordBytes || value.size() > kValueBytes) {
      throw std::invalid_argument("RPC III record '" + key + "' does not fit its field");
    }
    std::memcpy(&out[i * kRecordBytes], key.data(), key.size());
    std::memcpy(&out[i * kRecordBytes + kKeywordBytes], value.data(), value.size());
  }
  out.reserve(out.size() + padded * n_channels * 4);
  const auto per = static_cast<std::size_t>(kRpc3PointsPerFrame);
  for (std::size_t start = 0; start < padded; start += per) {  // one frame per group
    for (std::size_t ch = 0; ch < n_channels; ++ch) {
      for (std::size_t i = start; i < start + per; ++i) {
        const double v =
            c.values(static_cast<Eigen::Index>(std::min(i, n - 1)), static_cast<Eigen::Index>(ch));
        append_le(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
      }
    }
  }
  return out;
}

}  // namespace shake::control
