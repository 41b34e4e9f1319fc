// The shipped ground-motion records (data/ground_motions) as six-channel references, as
// bench/record_campaigns.sh builds them with `shakectl reference build`: X / Y / Z of table 1,
// table 2 the same 0.1 s later. El Centro and Loma Prieta: three recorded components, Y scaled
// by 0.6 so that its iterated drive stays inside the rig's 0.1 m. Kobe and Northridge: one
// horizontal component, on X, on Y 1.5 s later at 0.7 and on Z at 0.3 (a multi-axis use of a
// single component, named as such). Conditioned at the rig's rate and iteration band.
#pragma once

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"

namespace shake::test {

struct ShippedRecord {
  const char* name;
  std::array<const char*, 3> files;  ///< X, Y, Z
  double y_scale, y_delay_s, z_scale;
};

inline constexpr std::array<ShippedRecord, 4> kShippedRecords{{
    {"elcentro",
     {"elcentro1940_RSN6_ELC180.AT2", "elcentro1940_RSN6_ELC270.AT2",
      "elcentro1940_RSN6_ELC-UP.AT2"},
     0.6,
     0.0,
     1.0},
    {"lomaprieta",
     {"lomaprieta1989_RSN753_CLS000.AT2", "lomaprieta1989_RSN753_CLS090.AT2",
      "lomaprieta1989_RSN753_CLS-UP.AT2"},
     0.6,
     0.0,
     1.0},
    {"kobe", {"kobe1995_NIS090.AT2", "kobe1995_NIS090.AT2", "kobe1995_NIS090.AT2"}, 0.7, 1.5, 0.3},
    {"northridge",
     {"northridge1994_ARL360.at2", "northridge1994_ARL360.at2", "northridge1994_ARL360.at2"},
     0.7,
     1.5,
     0.3},
}};

inline const ShippedRecord& shipped_record(const std::string& name) {
  for (const auto& r : kShippedRecords) {
    if (name == r.name) return r;
  }
  throw std::invalid_argument("no shipped record named " + name);
}

/// `lead_s`: quiet before and after (at least 1 s).
inline control::Reference shipped_record_reference(const config::RigConfig& rig,
                                                   const ShippedRecord& record,
                                                   double lead_s = 1.0) {
  const std::string dir = std::string(SHAKE_SOURCE_DIR) + "/data/ground_motions/";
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
