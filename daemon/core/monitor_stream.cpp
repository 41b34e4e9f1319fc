#include "daemon/core/monitor_stream.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include "daemon/protocol/monitor_events.hpp"
#include "daemon/protocol/replies.hpp"

namespace shake::daemon {
namespace {

using protocol::GapEvent;
using protocol::has_field;
using protocol::SampleEvent;

constexpr std::size_t kNumberChars = 24;  // an integer or a double, shortest form
constexpr std::string_view kSampleHead = R"({"event":"sample","tick":)";
constexpr std::string_view kTimeKey = R"(,"t_s":)";
constexpr std::string_view kValuesKey = R"(,"values":[)";
constexpr std::string_view kSampleTail = "]}\n";
constexpr std::size_t kGapLineBound = 160;  // six integers and their keys
// Sample and gap lines are written by hand (no JSON object per sample); their keys are the
// protocol's (monitor_events.hpp), checked here.
static_assert(std::string_view(SampleEvent::kEvent) == "sample" && has_field<SampleEvent>("tick") &&
              has_field<SampleEvent>("t_s") && has_field<SampleEvent>("values"));
static_assert(std::string_view(GapEvent::kEvent) == "gap" && has_field<GapEvent>("from_tick") &&
              has_field<GapEvent>("ticks") && has_field<GapEvent>("samples") &&
              has_field<GapEvent>("ring") && has_field<GapEvent>("client"));

template <class T>
void append_number(std::string& out, T v) {
  char buffer[kNumberChars];
  out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, v).ptr);
}

void append_field(std::string& out, std::string_view key, std::uint64_t v) {
  out.append(key);
  append_number(out, v);
}

}  // namespace

MonitorStream::MonitorStream(MonitorSpec request, double fs_hz)
    : request_(std::move(request)),
      fs_hz_(fs_hz),
      line_bound_(kSampleHead.size() + kTimeKey.size() + kValuesKey.size() + kSampleTail.size() +
                  2 * kNumberChars + request_.signals.size() * (SignalRef::kMaxJsonChars + 1) +
                  kGapLineBound) {
  request_.decimation = std::max<std::uint64_t>(1, request_.decimation);
}

void MonitorStream::feed(const SampleRecord& r, std::size_t& room, const RunTarget* target) {
  const std::uint64_t dec = request_.decimation;
  if (!started_) {
    started_ = true;
    next_tick_ = r.tick;
    if (request_.duration_s) {
      end_tick_ = r.tick + static_cast<std::uint64_t>(std::llround(*request_.duration_s * fs_hz_));
    }
  }
  if (rig_done() || r.tick < next_tick_) return;
  if (r.tick > next_tick_) {
    // The ring dropped the records of the grid ticks in [next_tick_, r.tick) (up to the end).
    const std::uint64_t limit = end_tick_ ? std::min(r.tick, *end_tick_) : r.tick;
    const std::uint64_t missed = (limit - next_tick_ + dec - 1) / dec;
    lose(next_tick_, missed, true);
    next_tick_ += missed * dec;
    if (rig_done() || r.tick < next_tick_) return;
  }
  next_tick_ += dec;
  // Checked against the longest line this stream can write: a stalled client costs no
  // formatting, and the room is never overrun.
  if (room < line_bound_) {
    lose(r.tick, 1, false);
    return;
  }
  const std::size_t before = batch_.size();
  if (gap_.samples() > 0) write_gap();
  write_sample(r, target);
  room -= batch_.size() - before;
}

void MonitorStream::lose(std::uint64_t from_tick, std::uint64_t samples, bool by_ring) {
  if (samples == 0) return;
  if (gap_.samples() == 0) gap_.from_tick = from_tick;
  (by_ring ? gap_.ring : gap_.client) += samples;
  (by_ring ? totals_.lost_ring : totals_.lost_client) += samples;
}

void MonitorStream::write_gap() {
  const std::uint64_t k = gap_.samples();
  append_field(batch_, R"({"event":"gap","from_tick":)", gap_.from_tick);
  append_field(batch_, R"(,"ticks":)", k * request_.decimation);
  append_field(batch_, R"(,"samples":)", k);
  append_field(batch_, R"(,"ring":)", gap_.ring);
  append_field(batch_, R"(,"client":)", gap_.client);
  batch_.append("}\n");
  ++totals_.gaps;
  gap_ = Gap{};
}

void MonitorStream::write_sample(const SampleRecord& r, const RunTarget* target) {
  // Written in place: room for the longest line, then cut to what was written (one bounds
  // check per line instead of one per value).
  const std::size_t before = batch_.size();
  batch_.resize(before + line_bound_);
  char* p = batch_.data() + before;
  p = std::copy(kSampleHead.begin(), kSampleHead.end(), p);
  p = std::to_chars(p, p + kNumberChars, r.tick).ptr;
  p = std::copy(kTimeKey.begin(), kTimeKey.end(), p);
  p = std::to_chars(p, p + kNumberChars, r.time_s).ptr;
  p = std::copy(kValuesKey.begin(), kValuesKey.end(), p);
  for (std::size_t i = 0; i < request_.signals.size(); ++i) {
    if (i > 0) *p++ = ',';
    p = request_.signals[i].write_json(r, target, p);
  }
  p = std::copy(kSampleTail.begin(), kSampleTail.end(), p);
  batch_.resize(static_cast<std::size_t>(p - batch_.data()));
  ++totals_.samples;
}

void MonitorStream::finish(const char* reason) {
  if (gap_.samples() > 0) write_gap();
  batch_ += protocol::event_line(protocol::MonitorEndEvent{.samples = totals_.samples,
                                                           .lost = totals_.lost(),
                                                           .lost_ring = totals_.lost_ring,
                                                           .lost_client = totals_.lost_client,
                                                           .gaps = totals_.gaps,
                                                           .reason = reason});
}

}  // namespace shake::daemon
