// The shipped ground-motion records (data/ground_motions) as six-channel references, as
// data/six_channel_records.txt defines them for this helper and for
// bench/record_campaigns.sh alike: X / Y / Z of table 1, table 2 the same 0.1 s later,
// conditioned at the rig's rate and iteration band.
#pragma once

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"

namespace shake::test {

struct ShippedRecord {
  std::string name;
  std::array<std::string, 3> files;  ///< X, Y, Z
  double y_scale = 1, y_delay_s = 0, z_scale = 1;
};

inline std::string ground_motions_dir() {
  return std::string(SHAKE_SOURCE_DIR) + "/data/ground_motions/";
}

/// The record `name` of six_channel_records.txt (one line each: name, X / Y / Z file, Y's
/// scale and delay, Z's scale; '#' starts a comment).
inline ShippedRecord shipped_record(const std::string& name) {
  const std::string path = std::string(SHAKE_SOURCE_DIR) + "/data/six_channel_records.txt";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    ShippedRecord r;
    if (!(words >> r.name) || r.name != name) continue;
    if (!(words >> r.files[0] >> r.files[1] >> r.files[2] >> r.y_scale >> r.y_delay_s >>
          r.z_scale)) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": record '" + name +
                               "' wants three files and three numbers");
    }
    return r;
  }
  throw std::invalid_argument(path + ": no record named '" + name + "'");
}

/// `lead_s`: quiet before and after (at least 1 s).
inline control::Reference shipped_record_reference(const config::RigConfig& rig,
                                                   const ShippedRecord& record,
                                                   double lead_s = 1.0) {
  const std::string dir = ground_motions_dir();
  const auto names = config::channel_names(rig);
  std::vector<control::ChannelSource> sources;
  for (std::size_t c = 0; c < names.size(); ++c) {
    const std::size_t axis = c % 3;
    control::ChannelSource s;
    s.channel = names[c];
    s.file = dir + record.files[axis];
    s.scale = axis == 1 ? record.y_scale : axis == 2 ? record.z_scale : 1.0;
    s.delay_s = (axis == 1 ? record.y_delay_s : 0.0) + (c >= 3 ? 0.1 : 0.0);
    sources.push_back(s);
  }
  control::ConditioningSpec spec;
  spec.fs_hz = rig.fs_hz;
  spec.band_hz = rig.iteration.band_hz;
  spec.lead_s = std::max(1.0, lead_s);
  return control::condition(control::assemble_records(sources, names), spec).reference;
}

}  // namespace shake::test
