// MTS RPC III time-history files (`.rsp` responses, `.drv` drives, `.tim`): the format of MTS's
// iteration software (RPC Pro, the 469D's archives), as its published layout has it.
//
//   header  NUM_HEADER_BLOCKS blocks of 512 bytes, each four 128-byte records: a 32-byte
//           keyword and a 96-byte value, ASCII padded with NULs. The first three records are
//           FORMAT, NUM_HEADER_BLOCKS and NUM_PARAMS (how many records are in use).
//   keys    FORMAT       BINARY_IEEE_LITTLE_END, BINARY_IEEE_BIG_END, or BINARY (little-endian
//                        IEEE, as the open readers take it)
//           CHANNELS, DELTA_T (s), PTS_PER_FRAME, PTS_PER_GROUP (a multiple of PTS_PER_FRAME),
//           FRAMES, DATA_TYPE  SHORT_INTEGER (int16 x SCALE.CHAN_n) or FLOATING_POINT
//                        (float32 x SCALE.CHAN_n, 1 when absent)
//           UNITS.CHAN_n an acceleration (g, m/s^2, cm/s^2, ...: converted to g)
//           DESC.CHAN_n  the channel's name (CHAN_n when absent)
//           checked when present: FILE_TYPE (TIME_HISTORY), INT_FULL_SCALE (1 - 32768),
//           HALF_FRAMES (0: a half frame at the end is not read)
//   data    from byte 512 x NUM_HEADER_BLOCKS, FRAMES x PTS_PER_FRAME samples per channel, in
//           groups: group k holds PTS_PER_GROUP samples of channel 1, then of channel 2, ...
//           The last group is whole (padded) when the file holds it, else it holds only the
//           frames that are left.
//
// Every size is checked against the bounds of record_bounds.hpp and against the file's size
// before anything is allocated from it; every problem is a config::InputError naming the file,
// the keyword and the byte offset of its record (or of the data).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "control/reference/reference.hpp"

namespace shake::control {

/// Most samples (all channels) one RPC III file may carry: 16 channels of 1000 s at 1 kHz.
inline constexpr std::int64_t kMaxRpc3Values = std::int64_t{1} << 24;

/// Largest RPC III file read: the largest header and kMaxRpc3Values floats, with room for a
/// padded last group.
inline constexpr std::size_t kMaxRpc3FileBytes = std::size_t{96} << 20;

/// File extensions taken as RPC III: .rsp, .drv, .tim (any case).
bool is_rpc3_file(const std::string& path);

/// Every channel of the file as a Record in file order: channel = DESC.CHAN_n (or CHAN_n),
/// source = "file:n", units as written, samples in g.
RecordSet load_rpc3(const std::string& path);

/// Same from the file's bytes; `name` stands for the file in messages.
RecordSet parse_rpc3(std::string_view bytes, const std::string& name);

/// The channel `select` of `records` (from load_rpc3): a 1-based index or a DESC; empty: the
/// only channel, or the one whose DESC is `fallback`. An InputError listing the channels when
/// there is none such.
Record select_rpc3_channel(const RecordSet& records, const std::string& file,
                           const std::string& select, const std::string& fallback);

}  // namespace shake::control
