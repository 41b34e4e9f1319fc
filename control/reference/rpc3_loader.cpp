#include "control/reference/rpc3_loader.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include "config/diagnostic.hpp"
#include "control/io/text_file.hpp"
#include "control/reference/acceleration_units.hpp"
#include "control/reference/record_bounds.hpp"
#include "control/reference/rpc3_layout.hpp"

namespace shake::control {
namespace {

using rpc3::kBlockBytes;
using rpc3::kKeywordBytes;
using rpc3::kRecordBytes;

using config::Diagnostic;
using config::InputError;

constexpr long long kMaxHeaderBlocks = 256;  // the layout's 1024 parameters
constexpr long long kMaxChannels = 256;
constexpr long long kMaxPointsPerGroup = 32768;

struct Value {
  std::string text;
  std::size_t offset = 0;  ///< byte offset of the record
};

/// A field without its NUL padding (and blanks some writers pad with).
std::string field(std::string_view raw) {
  raw = raw.substr(0, std::min(raw.find('\0'), raw.size()));
  return std::string(trim(raw));
}

std::string at_byte(std::size_t offset) {
  return "at byte " + std::to_string(offset) + ": ";
}

class Header {
 public:
  Header(std::string_view bytes, const std::string& name) : name_(name) {
    if (bytes.size() < kBlockBytes) {
      fail("", 0,
           "the file is " + std::to_string(bytes.size()) +
               " bytes: an RPC III file starts with a 512-byte header block");
    }
    const char* first[] = {"FORMAT", "NUM_HEADER_BLOCKS", "NUM_PARAMS"};
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string key = field(bytes.substr(i * kRecordBytes, kKeywordBytes));
      if (key != first[i]) {
        fail(first[i], i * kRecordBytes,
             "not an RPC III header: record " + std::to_string(i + 1) + " is '" + key +
                 "', the layout begins FORMAT, NUM_HEADER_BLOCKS, NUM_PARAMS");
      }
    }
    const auto value_of = [&](std::size_t i) {
      return Value{
          field(bytes.substr(i * kRecordBytes + kKeywordBytes, kRecordBytes - kKeywordBytes)),
          i * kRecordBytes};
    };
    blocks_ = integer_of("NUM_HEADER_BLOCKS", value_of(1), 1, kMaxHeaderBlocks);
    header_bytes_ = static_cast<std::size_t>(blocks_) * kBlockBytes;
    if (header_bytes_ > bytes.size()) {
      fail("NUM_HEADER_BLOCKS", kRecordBytes,
           "truncated header: " + std::to_string(blocks_) + " blocks are " +
               std::to_string(header_bytes_) + " bytes, the file is " +
               std::to_string(bytes.size()));
    }
    const long long params = integer_of("NUM_PARAMS", value_of(2), 3, 4 * blocks_);
    for (std::size_t i = 0; i < static_cast<std::size_t>(params); ++i) {
      const std::size_t offset = i * kRecordBytes;
      const std::string key = field(bytes.substr(offset, kKeywordBytes));
      if (key.empty()) {
        fail("NUM_PARAMS", offset,
             "record " + std::to_string(i + 1) + " of the NUM_PARAMS = " + std::to_string(params) +
                 " in use has no keyword");
      }
      records_.emplace_back(key, value_of(i).text);
      const auto [it, fresh] = values_.emplace(key, value_of(i));
      if (!fresh) {
        fail(key, offset,
             "given twice (records at bytes " + std::to_string(it->second.offset) + " and " +
                 std::to_string(offset) + "): which one counts is unclear");
      }
    }
  }

  [[noreturn]] void fail(const std::string& key, std::size_t offset,
                         const std::string& message) const {
    throw InputError(Diagnostic{name_, 0, 0, key, at_byte(offset) + message});
  }

  [[nodiscard]] const Value* find(const std::string& key) const {
    const auto it = values_.find(key);
    return it == values_.end() ? nullptr : &it->second;
  }

  [[nodiscard]] const Value& get(const std::string& key) const {
    if (const Value* v = find(key)) return *v;
    throw InputError(Diagnostic{name_, 0, 0, key, "missing from the RPC III header"});
  }

  long long integer_of(const std::string& key, const Value& v, long long lo, long long hi) const {
    long long n = 0;
    if (parse_integer(v.text, n, lo, hi)) return n;
    // Some writers give integers as `2.048000E+03`.
    double d = 0.0;
    if (parse_double(v.text, d) && d == std::floor(d) && d >= static_cast<double>(lo) &&
        d <= static_cast<double>(hi)) {
      return static_cast<long long>(d);
    }
    fail(key, v.offset,
         "'" + v.text + "' is not an integer in [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]");
  }

  long long integer(const std::string& key, long long lo, long long hi) const {
    return integer_of(key, get(key), lo, hi);
  }

  double number(const std::string& key) const {
    const Value& v = get(key);
    double d = 0.0;
    if (!parse_double(v.text, d)) fail(key, v.offset, "'" + v.text + "' is not a number");
    return d;
  }

  [[nodiscard]] std::size_t header_bytes() const { return header_bytes_; }
  [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& records() const {
    return records_;
  }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  std::string name_;
  long long blocks_ = 0;
  std::size_t header_bytes_ = 0;
  std::map<std::string, Value> values_;
  std::vector<std::pair<std::string, std::string>> records_;
};

struct Channel {
  std::string desc, units;
  double scale = 1.0;  ///< SCALE.CHAN_n
  std::optional<double> g_per_unit;
};

struct Layout {
  bool big_endian = false;
  bool floating = false;
  std::size_t sample_bytes = 2;
  std::int64_t samples = 0;    ///< per channel
  std::int64_t per_group = 0;  ///< PTS_PER_GROUP
  bool padded = true;          ///< the last group whole
  double dt_s = 0.0;
  std::vector<Channel> channels;
};

Layout layout_of(const Header& h, std::size_t file_bytes) {
  Layout l;
  const std::string& format = h.get("FORMAT").text;
  if (format == "BINARY_IEEE_BIG_END") {
    l.big_endian = true;
  } else if (format != "BINARY_IEEE_LITTLE_END" && format != "BINARY") {
    h.fail("FORMAT", 0,
           "'" + format + "' is not read (BINARY_IEEE_LITTLE_END, BINARY_IEEE_BIG_END or BINARY)");
  }
  if (const Value* t = h.find("FILE_TYPE"); t && t->text != "TIME_HISTORY") {
    h.fail("FILE_TYPE", t->offset, "'" + t->text + "' is not a time history (TIME_HISTORY)");
  }
  // The layout's default, and the open readers': a file without DATA_TYPE holds int16.
  if (const Value* type = h.find("DATA_TYPE"); type && type->text == "FLOATING_POINT") {
    l.floating = true;
    l.sample_bytes = 4;
  } else if (type && type->text != "SHORT_INTEGER") {
    h.fail("DATA_TYPE", type->offset,
           "'" + type->text + "' is not a data type of the layout (SHORT_INTEGER, FLOATING_POINT)");
  }
  if (const Value* f = h.find("INT_FULL_SCALE")) h.integer_of("INT_FULL_SCALE", *f, 1, 32768);
  const Value* half = h.find("HALF_FRAMES");
  const bool half_frame = half != nullptr && h.integer_of("HALF_FRAMES", *half, 0, 1) == 1;
  const auto n_channels = h.integer("CHANNELS", 1, kMaxChannels);
  l.dt_s = h.number("DELTA_T");
  if (const auto why = sample_interval_problem(l.dt_s)) {
    h.fail("DELTA_T", h.get("DELTA_T").offset, *why);
  }
  l.per_group = h.integer("PTS_PER_GROUP", 1, kMaxPointsPerGroup);
  const auto per_frame = h.integer("PTS_PER_FRAME", 1, l.per_group);
  if (l.per_group % per_frame != 0) {
    h.fail("PTS_PER_GROUP", h.get("PTS_PER_GROUP").offset,
           std::to_string(l.per_group) +
               " is not a whole number of frames of PTS_PER_FRAME = " + std::to_string(per_frame));
  }
  const auto frames = h.integer("FRAMES", half_frame ? 0 : 1, kMaxRecordSamples);
  // A half frame at the end: FRAMES whole frames and half of one more.
  l.samples = frames * per_frame + (half_frame ? per_frame / 2 : 0);  // < 2^38: no overflow
  if (l.samples < 1) h.fail("FRAMES", h.get("FRAMES").offset, "the file holds no sample");
  if (const auto why = record_length_problem(static_cast<double>(l.samples), l.dt_s)) {
    h.fail("FRAMES", h.get("FRAMES").offset,
           "FRAMES x PTS_PER_FRAME = " + std::to_string(l.samples) + ": " + *why);
  }
  if (l.samples * n_channels > kMaxRpc3Values) {
    h.fail("CHANNELS", h.get("CHANNELS").offset,
           std::to_string(n_channels) + " channels of " + std::to_string(l.samples) +
               " samples are more than the " + std::to_string(kMaxRpc3Values) +
               " values a file may carry");
  }
  for (long long c = 1; c <= n_channels; ++c) {
    const std::string n = std::to_string(c);
    Channel ch;
    const Value* desc = h.find("DESC.CHAN_" + n);
    ch.desc = desc && !desc->text.empty() ? desc->text : "CHAN_" + n;
    const Value* units = h.find("UNITS.CHAN_" + n);
    ch.units = units != nullptr ? units->text : "";
    ch.g_per_unit = g_per_unit(ch.units);
    const std::string scale_key = "SCALE.CHAN_" + n;
    // FLOATING_POINT samples are the values (scale 1 when absent); int16 counts without a
    // scale have no magnitude, so a SHORT_INTEGER channel needs one.
    ch.scale = l.floating && !h.find(scale_key) ? 1.0 : h.number(scale_key);
    if (!(ch.scale != 0.0)) h.fail(scale_key, h.get(scale_key).offset, "the scale must not be 0");
    l.channels.push_back(std::move(ch));
  }
  // Whole groups (the last padded), or the last group cut to the frames left: both exactly
  // channels x samples x bytes, from the header's end.
  const auto row = static_cast<std::int64_t>(l.channels.size() * l.sample_bytes);
  const std::int64_t groups = (l.samples + l.per_group - 1) / l.per_group;
  const std::int64_t whole = groups * l.per_group * row;
  const std::int64_t cut = l.samples * row;
  const auto available = static_cast<std::int64_t>(file_bytes - h.header_bytes());
  l.padded = available >= whole;
  if (available < cut) {
    throw InputError(Diagnostic{
        h.name(), 0, 0, "FRAMES",
        at_byte(file_bytes) + "truncated data: " + std::to_string(l.channels.size()) +
            " channels x " + std::to_string(l.samples) + " samples (FRAMES x PTS_PER_FRAME) of " +
            std::to_string(l.sample_bytes) + " bytes need " + std::to_string(cut) +
            " bytes from byte " + std::to_string(h.header_bytes()) + ", the file ends at byte " +
            std::to_string(file_bytes)});
  }
  return l;
}

template <class Raw, class Bits>
void copy_samples(const char* from, std::size_t n, bool swap, Raw* to) {
  for (std::size_t i = 0; i < n; ++i) {
    Bits bits;
    std::memcpy(&bits, from + i * sizeof(Bits), sizeof(Bits));
    if (swap) {
      Bits r = 0;
      for (std::size_t b = 0; b < sizeof(Bits); ++b) {
        r = static_cast<Bits>((r << 8) | ((bits >> (8 * b)) & 0xFF));
      }
      bits = r;
    }
    std::memcpy(to + i, &bits, sizeof(Bits));
  }
}

/// Channel `c`'s samples in its engineering units (the scale applied).
Eigen::VectorXd decode(const Layout& l, std::string_view data, std::size_t c) {
  const bool swap = l.big_endian != (std::endian::native == std::endian::big);
  const auto n_channels = static_cast<std::int64_t>(l.channels.size());
  const auto bytes = static_cast<std::int64_t>(l.sample_bytes);
  Eigen::VectorXd out(l.samples);
  Eigen::VectorXf floats(l.per_group);
  Eigen::Matrix<std::int16_t, Eigen::Dynamic, 1> shorts(l.per_group);
  for (std::int64_t start = 0, group = 0; start < l.samples; start += l.per_group, ++group) {
    const std::int64_t n = std::min(l.per_group, l.samples - start);
    const std::int64_t stride = l.padded ? l.per_group : n;  // a channel's run in this group
    const std::int64_t at =
        group * l.per_group * n_channels * bytes + static_cast<std::int64_t>(c) * stride * bytes;
    const char* from = data.data() + at;
    const auto count = static_cast<std::size_t>(n);
    if (l.floating) {
      copy_samples<float, std::uint32_t>(from, count, swap, floats.data());
      out.segment(start, n) = floats.head(n).cast<double>();
    } else {
      copy_samples<std::int16_t, std::uint16_t>(from, count, swap, shorts.data());
      out.segment(start, n) = shorts.head(n).cast<double>();
    }
  }
  out *= l.channels[c].scale;
  return out;
}

}  // namespace

bool is_rpc3_file(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".rsp" || ext == ".drv" || ext == ".tim";
}

Rpc3File load_rpc3_file(const std::string& path) {
  return parse_rpc3_file(read_text_file(path, kMaxRpc3FileBytes), path);
}

Rpc3File parse_rpc3_file(std::string_view bytes, const std::string& name) {
  const Header header(bytes, name);
  const Layout layout = layout_of(header, bytes.size());
  const std::string_view data = bytes.substr(header.header_bytes());
  Rpc3File file;
  file.dt_s = layout.dt_s;
  file.header = header.records();
  for (std::size_t c = 0; c < layout.channels.size(); ++c) {
    const Channel& ch = layout.channels[c];
    Rpc3Channel out{ch.desc, ch.units, ch.scale, decode(layout, data, c), ch.g_per_unit};
    if (!out.values.allFinite()) {
      Eigen::Index worst = 0;
      (!out.values.array().isFinite()).cast<int>().maxCoeff(&worst);
      throw InputError(Diagnostic{name, 0, 0, "SCALE.CHAN_" + std::to_string(c + 1),
                                  "channel " + std::to_string(c + 1) + " (" + ch.desc +
                                      "), sample " + std::to_string(worst) +
                                      ": not a finite number"});
    }
    file.channels.push_back(std::move(out));
  }
  return file;
}

Record rpc3_record(const Rpc3File& file, std::size_t index, const std::string& name) {
  const Rpc3Channel& ch = file.channels.at(index);
  const std::string n = std::to_string(index + 1);
  if (!ch.g_per_unit) {
    throw InputError(Diagnostic{name, 0, 0, "UNITS.CHAN_" + n,
                                "channel " + n + " (" + ch.desc + ") is in '" + ch.units +
                                    "', not an acceleration (" + acceleration_units_list() +
                                    "): a reference is the table's acceleration"});
  }
  Record r;
  r.channel = ch.desc;
  r.source = name + ":" + n;
  r.dt_s = file.dt_s;
  r.units = ch.units;
  r.g = ch.values * *ch.g_per_unit;
  Eigen::Index worst = 0;
  r.g.cwiseAbs().maxCoeff(&worst);
  if (const auto why = sample_value_problem(r.g[worst])) {
    throw InputError(Diagnostic{
        name, 0, 0, "DESC.CHAN_" + n,
        "channel " + n + " (" + ch.desc + "), sample " + std::to_string(worst) + ": " + *why});
  }
  return r;
}

RecordSet load_rpc3(const std::string& path) {
  return parse_rpc3(read_text_file(path, kMaxRpc3FileBytes), path);
}

RecordSet parse_rpc3(std::string_view bytes, const std::string& name) {
  const Rpc3File file = parse_rpc3_file(bytes, name);
  RecordSet records;
  for (std::size_t c = 0; c < file.channels.size(); ++c) {
    if (file.channels[c].g_per_unit) records.push_back(rpc3_record(file, c, name));
  }
  return records;
}

Record select_rpc3_channel(const Rpc3File& file, const std::string& path, const std::string& select,
                           const std::string& fallback) {
  std::vector<std::string> names;
  for (const auto& c : file.channels) names.push_back(c.desc);
  const auto by_name = [&](const std::string& desc) -> std::optional<std::size_t> {
    const auto it = std::find(names.begin(), names.end(), desc);
    if (it == names.end()) return std::nullopt;
    return static_cast<std::size_t>(it - names.begin());
  };
  long long index = 0;
  std::optional<std::size_t> found;
  if (select.empty()) {
    found = file.channels.size() == 1 ? std::optional<std::size_t>(0) : by_name(fallback);
  } else if (parse_integer(select, index, 1, static_cast<long long>(file.channels.size()))) {
    found = static_cast<std::size_t>(index - 1);
  } else {
    found = by_name(select);
  }
  if (!found) {
    const std::string what = select.empty()
                                 ? "no channel named " + fallback + " (give FILE:N or FILE:DESC)"
                                 : "no channel '" + select + "'";
    throw InputError(Diagnostic{path, 0, 0, "DESC.CHAN_n",
                                what + "; the file has channels 1-" + std::to_string(names.size()) +
                                    " " + config::name_list(names)});
  }
  return rpc3_record(file, *found, path);
}

}  // namespace shake::control
