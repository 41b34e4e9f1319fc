// Splits a byte stream into protocol lines, refusing lines over the size limit.
//
// A line longer than the limit is not buffered: its bytes are dropped up to the next newline
// and it is reported once as oversized, so a misbehaving client cannot make the daemon grow.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace shake::daemon {

inline constexpr std::size_t kMaxLineBytes = 64 * 1024;

struct FramedLine {
  std::string text;  ///< without the newline (and without a trailing '\r')
  bool oversized = false;
};

class LineFramer {
 public:
  explicit LineFramer(std::size_t max_bytes = kMaxLineBytes) : max_bytes_(max_bytes) {}

  /// Feeds received bytes; complete lines (and oversize reports) are appended to `out`.
  void feed(std::string_view bytes, std::vector<FramedLine>& out);
  /// The end of the stream: a last line without its newline (`printf '{...}' | socat`, or a
  /// client ending lines with a bare '\r') is a line too.
  void finish(std::vector<FramedLine>& out);

 private:
  std::size_t max_bytes_;
  std::string partial_;
  bool discarding_ = false;
};

}  // namespace shake::daemon
