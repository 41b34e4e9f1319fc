// MTS RPC III time-history files (`.rsp` responses, `.drv` drives, `.tim`): the format of MTS's
// iteration software (RPC Pro, the 469D's archives), as its published layout has it.
//
//   header  NUM_HEADER_BLOCKS blocks of 512 bytes, each four 128-byte records: a 32-byte
//           keyword and a 96-byte value, ASCII padded with NULs. The first three records are
//           FORMAT, NUM_HEADER_BLOCKS and NUM_PARAMS (how many records are in use).
//   keys    FORMAT       BINARY_IEEE_LITTLE_END, BINARY_IEEE_BIG_END, or BINARY (little-endian
//                        IEEE, as the open readers take it)
//           CHANNELS, DELTA_T (s), PTS_PER_FRAME, PTS_PER_GROUP (a multiple of PTS_PER_FRAME),
//           FRAMES (whole frames), HALF_FRAMES (1: half a frame more, at the end; 0 when
//           absent), DATA_TYPE  SHORT_INTEGER (int16 x SCALE.CHAN_n; the default when
//                        absent, as the format's readers take it) or FLOATING_POINT (float32
//                        x SCALE.CHAN_n)
//           SCALE.CHAN_n counts (SHORT_INTEGER) or values (FLOATING_POINT: 1 when absent)
//                        to units
//           UNITS.CHAN_n as written, any unit ("" when absent); a channel used as a reference
//                        must be an acceleration (g, m/s^2, cm/s^2, ...: converted to g)
//           DESC.CHAN_n  the channel's name (CHAN_n when absent)
//           checked when present: FILE_TYPE (TIME_HISTORY), INT_FULL_SCALE (1 - 32768)
//           every other record (PARTITIONS, PART.CHAN_n, MAP.CHAN_n, LOWER_LIMIT.CHAN_n, a
//           writer's own keys) is kept as written, not an error
//   data    from byte 512 x NUM_HEADER_BLOCKS, FRAMES x PTS_PER_FRAME samples per channel, in
//           groups: group k holds PTS_PER_GROUP samples of channel 1, then of channel 2, ...
//           The last group is whole (padded) when the file holds it, else it holds only the
//           frames that are left.
//
// Every size is checked against the bounds of record_bounds.hpp and against the file's size
// before anything is allocated from it; every problem is a config::InputError naming the file,
// the keyword and the byte offset of its record (or of the data).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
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

/// One channel of an RPC III file as written.
struct Rpc3Channel {
  std::string desc;                  ///< DESC.CHAN_n, or CHAN_n
  std::string units;                 ///< UNITS.CHAN_n as written ("" when absent)
  double scale = 1.0;                ///< SCALE.CHAN_n (1 when absent)
  Eigen::VectorXd values;            ///< in `units` (the scale applied)
  std::optional<double> g_per_unit;  ///< when `units` is an acceleration
};

/// Every channel of a file, whatever its unit, and every header record.
struct Rpc3File {
  double dt_s = 0.0;
  std::vector<Rpc3Channel> channels;
  std::vector<std::pair<std::string, std::string>> header;  ///< every record, in file order
};

/// The file at `path` (read with the bound of kMaxRpc3FileBytes).
Rpc3File load_rpc3_file(const std::string& path);

/// Same from the file's bytes; `name` stands for the file in messages.
Rpc3File parse_rpc3_file(std::string_view bytes, const std::string& name);

/// Channel `index` (0-based) of `file` as a reference Record: channel = its DESC, source =
/// "name:n", samples in g. An InputError naming the channel and its unit when it is not an
/// acceleration, or a sample beyond the record bounds (a wrong unit).
Record rpc3_record(const Rpc3File& file, std::size_t index, const std::string& name);

/// The acceleration channels of the file as Records (the others are left out).
RecordSet load_rpc3(const std::string& path);
RecordSet parse_rpc3(std::string_view bytes, const std::string& name);

/// The channel `select` of the file at `path`: a 1-based index or a DESC; empty: the only
/// channel, or the one whose DESC is `fallback`. An InputError listing the channels when there
/// is none such, or naming the channel when it is not an acceleration.
Record select_rpc3_channel(const Rpc3File& file, const std::string& path, const std::string& select,
                           const std::string& fallback);

}  // namespace shake::control
