#include "daemon/core/telemetry.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace shake::daemon {
namespace {

// Records per round: at 1 kHz a round takes what 2 ms brought; in fast virtual time the
// streams are flushed every 1024 records, so that the socket thread writes in between.
constexpr std::size_t kRecordsPerRound = 1024;
constexpr auto kIdleSleep = std::chrono::milliseconds(2);
// A stream's lines go to the socket server in pieces of about this size, so that the batch
// (kept for reuse) stays small however much a round brings.
constexpr std::size_t kBatchBytes = std::size_t{16} * 1024;
// The wall-time bound of a stream lets a rig that stands still (virtual time, idle) end it; on
// the real clock the rig time must win, so the wall bound waits a little longer.
constexpr auto kWallGrace = std::chrono::milliseconds(500);

}  // namespace

Telemetry::Telemetry(RigSession& session, SocketServer& server)
    : session_(session), server_(server), fs_hz_(session.rig().fs_hz) {}

Telemetry::~Telemetry() {
  try {
    stop();
  } catch (const std::exception& e) {
    spdlog::error("telemetry: {}", e.what());
  }
}

void Telemetry::start() {
  quit_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Telemetry::stop() {
  if (!thread_.joinable()) return;
  quit_ = true;
  thread_.join();
  {
    const std::lock_guard lock(ops_mutex_);
    stopped_ = true;
  }
  // The servo thread has stopped: what is left in the ring is the streams' last samples.
  take_ops();
  for (;;) {
    refresh_rooms();
    if (drain(kRecordsPerRound) < kRecordsPerRound) break;
    flush_monitors(false);
  }
  drain_loop_events();
  flush_monitors(true);
}

void Telemetry::add_monitor(MonitorSpec request) {
  {
    const std::lock_guard lock(ops_mutex_);
    if (!stopped_) {
      counts_[request.connection] += 1;
      ops_.emplace_back(std::move(request));
      return;
    }
  }
  // Shutting down: the stream would never see a record; it ends as every stream does.
  const ConnectionId id = request.connection;
  MonitorStream ended(std::move(request), fs_hz_);
  ended.finish("shutdown");
  if (server_.send(id, ended.batch())) server_.set_streaming(id, false);
}

void Telemetry::remove(ConnectionId id) {
  const std::lock_guard lock(ops_mutex_);
  counts_.erase(id);
  ops_.emplace_back(id);
}

std::size_t Telemetry::monitors_of(ConnectionId id) const {
  const std::lock_guard lock(ops_mutex_);
  const auto it = counts_.find(id);
  return it == counts_.end() ? 0 : it->second;
}

void Telemetry::forget(ConnectionId id) {
  const std::lock_guard lock(ops_mutex_);
  const auto it = counts_.find(id);
  if (it == counts_.end()) return;
  if (--it->second == 0) counts_.erase(it);
}

void Telemetry::loop() {
  while (!quit_.load()) {
    take_ops();
    refresh_rooms();
    const std::size_t n = drain(kRecordsPerRound);
    drain_loop_events();
    flush_monitors(false);
    if (n < kRecordsPerRound) std::this_thread::sleep_for(kIdleSleep);
  }
}

void Telemetry::take_ops() {
  taken_.clear();
  {
    const std::lock_guard lock(ops_mutex_);
    taken_.swap(ops_);
  }
  const auto now = std::chrono::steady_clock::now();
  for (Op& op : taken_) {
    if (auto* id = std::get_if<ConnectionId>(&op)) {
      monitors_.remove_if([&](const Active& a) { return a.stream.connection() == *id; });
      continue;
    }
    auto& request = std::get<MonitorSpec>(op);
    Active a{MonitorStream(std::move(request), fs_hz_), {}, nullptr};
    if (const auto& d = a.stream.request().duration_s) {
      a.wall_end = now + kWallGrace +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(*d));
    }
    monitors_.push_back(std::move(a));
  }
  taken_.clear();
}

void Telemetry::refresh_rooms() {
  rooms_.clear();
  for (Active& a : monitors_) {
    const auto [it, fresh] = rooms_.try_emplace(a.stream.connection(), 0);
    if (fresh) it->second = server_.stream_room(a.stream.connection());
    a.room = &it->second;
  }
}

std::size_t Telemetry::drain(std::size_t max_records) {
  rt::Sequenced<SampleRecord> s;
  std::size_t n = 0;
  const std::shared_ptr<const RunTarget> target = session_.run_target();
  while (n < max_records && session_.samples().pop(s)) {
    if (have_seq_ && s.seq > last_seq_ + 1) gaps_.fetch_add(s.seq - last_seq_ - 1);
    last_seq_ = s.seq;
    have_seq_ = true;
    feed(s.value, target.get());
    ++n;
  }
  return n;
}

void Telemetry::feed(const SampleRecord& r, const RunTarget* target) {
  records_.fetch_add(1, std::memory_order_relaxed);
  float peak = 0;
  for (float v : r.valve) peak = std::max(peak, std::abs(v));
  last_max_valve_.store(peak, std::memory_order_relaxed);
  for (Active& a : monitors_) {
    if (a.gone) continue;
    a.stream.feed(r, *a.room, target);
    if (a.stream.batch().size() >= kBatchBytes) send_batch(a);
  }
}

bool Telemetry::send_batch(Active& a) {
  std::string& batch = a.stream.batch();
  if (!a.gone && !batch.empty()) a.gone = !server_.send(a.stream.connection(), batch);
  batch.clear();
  return !a.gone;
}

void Telemetry::flush_monitors(bool final_pass) {
  const auto now = std::chrono::steady_clock::now();
  for (auto it = monitors_.begin(); it != monitors_.end();) {
    MonitorStream& m = it->stream;
    const bool wall_done = m.request().duration_s && now >= it->wall_end;
    const char* reason = m.rig_done() || wall_done ? "duration" : final_pass ? "shutdown" : nullptr;
    if (reason != nullptr) {
      m.finish(reason);
      forget(m.connection());  // before monitor_end goes out: the client may start another
    }
    // Samples were written within the connection's room; the end lines must go out (or the
    // connection is closed), so everything goes through the queue that never drops a line.
    const bool alive = send_batch(*it);
    if (reason != nullptr && alive) server_.set_streaming(m.connection(), false);
    if (reason == nullptr && !alive) forget(m.connection());
    it = reason != nullptr || !alive ? monitors_.erase(it) : std::next(it);
  }
}

void Telemetry::drain_loop_events() {
  rt::Sequenced<rt::LoopEvent> e;
  while (session_.loop_events().pop(e)) {
    const auto& v = e.value;
    switch (v.kind) {
      case rt::LoopEventKind::DeadlineMissed:
        spdlog::warn("servo loop: deadline missed at period {} ({} period(s) skipped)",
                     v.period_index, v.value);
        break;
      case rt::LoopEventKind::MissFault:
        spdlog::error("servo loop: {} consecutive missed periods at period {}: fault latched",
                      v.value, v.period_index);
        break;
      case rt::LoopEventKind::ClockError:
        spdlog::error("servo loop: clock sleep failed at period {} (errno {})", v.period_index,
                      v.value);
        break;
    }
  }
}

}  // namespace shake::daemon
