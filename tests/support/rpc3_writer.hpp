// A small writer of MTS RPC III time-history files to the published layout, for tests: 512-byte
// header blocks of 128-byte keyword/value records (FORMAT, NUM_HEADER_BLOCKS, NUM_PARAMS
// first), then the data demultiplexed in groups (PTS_PER_GROUP samples of each channel in
// turn), the last group whole (zero padded) or cut to the frames left. Tests change `extra`
// records or the bytes afterwards to make damaged files.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace shake::test {

struct Rpc3Channel {
  std::string desc, units = "g";
  std::vector<double> values;  ///< in the channel's units
};

struct Rpc3File {
  bool floating = false;    ///< FLOATING_POINT (else SHORT_INTEGER)
  bool big_endian = false;  ///< BINARY_IEEE_BIG_END (else BINARY_IEEE_LITTLE_END)
  bool pad_last_group = true;
  bool half_frame = false;  ///< HALF_FRAMES 1: the last frame half full (FRAMES counts the whole)
  bool with_data_type = true;  ///< false: no DATA_TYPE record (the readers' default applies)
  double dt_s = 0.005;
  int pts_per_frame = 256;
  int frames_per_group = 4;
  std::vector<Rpc3Channel> channels;
  std::vector<std::pair<std::string, std::string>> extra;  ///< more records (or replacements)
  std::vector<std::string> omit;  ///< records left out (optional keys a writer does not give)

  /// int16 steps of channel c: its peak at 32000 counts.
  [[nodiscard]] double scale(std::size_t c) const {
    double peak = 0.0;
    for (const double v : channels[c].values) peak = std::max(peak, std::abs(v));
    return peak > 0.0 ? peak / 32000.0 : 1.0;
  }

  /// Whole frames (with half_frame: the frames before the half one).
  [[nodiscard]] int frames() const {
    std::size_t n = 0;
    for (const auto& c : channels) n = std::max(n, c.values.size());
    const auto per = static_cast<std::size_t>(pts_per_frame);
    return static_cast<int>(half_frame ? n / per : (n + per - 1) / per);
  }
  /// Samples per channel the file holds.
  [[nodiscard]] std::size_t samples() const {
    return static_cast<std::size_t>(frames() * pts_per_frame +
                                    (half_frame ? pts_per_frame / 2 : 0));
  }

  [[nodiscard]] std::string bytes() const {
    char number[64];
    const auto fmt = [&](double v) {
      std::snprintf(number, sizeof number, "%.9E", v);
      return std::string(number);
    };
    std::vector<std::pair<std::string, std::string>> records = {
        {"FORMAT", big_endian ? "BINARY_IEEE_BIG_END" : "BINARY_IEEE_LITTLE_END"},
        {"NUM_HEADER_BLOCKS", ""},
        {"NUM_PARAMS", ""},
        {"FILE_TYPE", "TIME_HISTORY"},
        {"DATA_TYPE", with_data_type ? (floating ? "FLOATING_POINT" : "SHORT_INTEGER") : ""},
        {"TIME_TYPE", "RESPONSE"},
        {"DELTA_T", fmt(dt_s)},
        {"CHANNELS", std::to_string(channels.size())},
        {"PTS_PER_FRAME", std::to_string(pts_per_frame)},
        {"PTS_PER_GROUP", std::to_string(pts_per_frame * frames_per_group)},
        {"FRAMES", std::to_string(frames())},
        {"HALF_FRAMES", half_frame ? "1" : "0"},
        {"INT_FULL_SCALE", "32768"},
        {"REPEATS", "1"}};
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const std::string n = std::to_string(c + 1);
      records.push_back({"DESC.CHAN_" + n, channels[c].desc});
      records.push_back({"UNITS.CHAN_" + n, channels[c].units});
      records.push_back({"SCALE.CHAN_" + n, fmt(floating ? 1.0 : scale(c))});
    }
    for (const auto& record : extra) {  // not a structured binding: clang 14 cannot capture one
      const auto it = std::find_if(records.begin(), records.end(),
                                   [&](const auto& r) { return r.first == record.first; });
      if (it == records.end()) {
        records.push_back(record);
      } else {
        it->second = record.second;
      }
    }
    records.erase(std::remove_if(records.begin() + 3, records.end(),
                                 [&](const auto& r) {
                                   return (r.first == "DATA_TYPE" && r.second.empty()) ||
                                          std::find(omit.begin(), omit.end(), r.first) !=
                                              omit.end();
                                 }),
                  records.end());
    const std::size_t blocks = (records.size() + 3) / 4;
    if (records[1].second.empty()) records[1].second = std::to_string(blocks);
    if (records[2].second.empty()) records[2].second = std::to_string(records.size());
    std::string out(blocks * 512, '\0');
    for (std::size_t i = 0; i < records.size(); ++i) {
      std::memcpy(&out[i * 128], records[i].first.data(),
                  std::min<std::size_t>(32, records[i].first.size()));
      std::memcpy(&out[i * 128 + 32], records[i].second.data(),
                  std::min<std::size_t>(96, records[i].second.size()));
    }
    const std::size_t samples = this->samples();
    const std::size_t per_group = static_cast<std::size_t>(pts_per_frame * frames_per_group);
    for (std::size_t start = 0; start < samples; start += per_group) {
      const std::size_t n = pad_last_group ? per_group : std::min(per_group, samples - start);
      for (std::size_t c = 0; c < channels.size(); ++c) {
        for (std::size_t i = start; i < start + n; ++i) {
          const double v = i < channels[c].values.size() ? channels[c].values[i] : 0.0;
          if (floating) {
            append(out, std::bit_cast<std::uint32_t>(static_cast<float>(v)));
          } else {
            const auto count = static_cast<std::int16_t>(std::lround(v / scale(c)));
            append(out, std::bit_cast<std::uint16_t>(count));
          }
        }
      }
    }
    return out;
  }

  void write(const std::string& path) const {
    const std::string b = bytes();
    std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
  }

 private:
  template <class Bits>
  void append(std::string& out, Bits bits) const {
    for (std::size_t b = 0; b < sizeof(Bits); ++b) {
      const std::size_t shift = 8 * (big_endian ? sizeof(Bits) - 1 - b : b);
      out += static_cast<char>((bits >> shift) & 0xFF);
    }
  }
};

}  // namespace shake::test
