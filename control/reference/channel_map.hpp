// Which file drives which rig channel.
//
// Command line: one `CHANNEL=SOURCE` per channel, SOURCE being an AT2 file, `FILE.csv:COLUMN`
// (a column of a reference CSV), `FILE.rsp:N` or `FILE.rsp:DESC` (a channel of an RPC III
// file, .rsp/.drv/.tim, by 1-based index or DESC.CHAN_n; without one: the channel whose DESC
// is the rig channel's name, or the file's only channel), or `zero` (a quiet channel);
// optional `*SCALE` and `@DELAY_S` suffixes, e.g. `X2=elcentro.AT2*0.8@0.05`.
// YAML (paths relative to the YAML file):
//     channels:
//       X1: elcentro1940_RSN6_ELC180.AT2
//       Y1: {file: elcentro1940_RSN6_ELC270.AT2, scale: 1.0}
//       Z1: {file: elcentro1940_RSN6_ELC-UP.AT2}
//       X2: {file: elcentro1940_RSN6_ELC180.AT2, delay_s: 0.05}
//       Y2: zero
//       Z2: {file: run.rsp, column: 3}     # RPC III channel 3 (or its DESC)
// A whole reference CSV (`t_s,X1,...`) maps by column name.
#pragma once

#include <string>
#include <vector>

#include "control/reference/reference.hpp"

namespace shake::control {

struct ChannelSource {
  std::string channel;
  std::string file;    ///< AT2, CSV or RPC III; empty for a quiet channel
  std::string column;  ///< CSV column, RPC III DESC or index; empty: the channel's own name
  double scale = 1.0;
  double delay_s = 0.0;
};

/// Parses `CHANNEL=SOURCE[*SCALE][@DELAY]`; throws std::invalid_argument naming the argument.
ChannelSource parse_channel_argument(const std::string& argument);

/// Reads a channel map YAML; throws config::InputError naming file, line and key.
std::vector<ChannelSource> load_channel_map(const std::string& path);

/// Loads every source into a record for `channels` (in that order); a channel without a
/// source is an error naming it; a quiet channel gets zeros as long as the others.
RecordSet assemble_records(const std::vector<ChannelSource>& sources,
                           const std::vector<std::string>& channels);

/// Records of a reference CSV mapped by column name onto `channels` (missing: an error).
RecordSet records_from_csv(const std::string& path, const std::vector<std::string>& channels);

}  // namespace shake::control
