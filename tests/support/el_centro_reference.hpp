// The shipped El Centro 1940 record (NGA-West2 RSN6, 180 / 270 / UP) as the six-channel
// reference of the real-record test (tests/integration) and the bench studies
// (iteration_study, vertical_floor): X / Y / Z of table 1, table 2 the same 0.1 s later, the
// 270 component scaled by 0.6 (its iterated drive needs more than the rig's 0.1 m in y at full
// scale), conditioned at the rig's rate and iteration band.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "config/load.hpp"
#include "control/reference/channel_map.hpp"
#include "control/reference/conditioning.hpp"

namespace shake::test {

/// `duration_s` (0: the record with the default 1 s lead) sets the lead-in and lead-out so
/// that the reference lasts about that long.
inline control::Reference el_centro_reference(const config::RigConfig& rig,
                                              double duration_s = 0.0) {
  const std::string dir = std::string(SHAKE_SOURCE_DIR) + "/data/ground_motions/";
  const char* files[] = {"elcentro1940_RSN6_ELC180.AT2", "elcentro1940_RSN6_ELC270.AT2",
                         "elcentro1940_RSN6_ELC-UP.AT2"};
  std::vector<control::ChannelSource> sources;
  const auto names = config::channel_names(rig);
  for (std::size_t c = 0; c < names.size(); ++c) {
    control::ChannelSource s;
    s.channel = names[c];
    s.file = dir + files[c % 3];
    s.delay_s = c >= 3 ? 0.1 : 0.0;
    s.scale = c % 3 == 1 ? 0.6 : 1.0;
    sources.push_back(s);
  }
  control::ConditioningSpec spec;
  spec.fs_hz = rig.fs_hz;
  spec.band_hz = rig.iteration.band_hz;
  const double record_s = 53.72 + 0.1;  // the record and table 2's delay
  spec.lead_s = std::max(1.0, (duration_s - record_s) / 2.0);
  return control::condition(control::assemble_records(sources, names), spec).reference;
}

}  // namespace shake::test
