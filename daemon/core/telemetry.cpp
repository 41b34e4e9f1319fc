#include "daemon/core/telemetry.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "daemon/protocol/replies.hpp"

namespace shake::daemon {

using nlohmann::json;
using protocol::event_line;

Telemetry::Telemetry(RigSession& session, SocketServer& server)
    : session_(session), server_(server) {}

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
  while (drain_once()) {
  }
  flush_monitors(true);
}

void Telemetry::add_monitor(MonitorRequest request) {
  Monitor m;
  m.request = std::move(request);
  const std::lock_guard lock(mutex_);
  monitors_.push_back(std::move(m));
}

void Telemetry::remove(ConnectionId id) {
  const std::lock_guard lock(mutex_);
  monitors_.remove_if([&](const Monitor& m) { return m.request.connection == id; });
}

void Telemetry::loop() {
  while (!quit_.load()) {
    const bool any = drain_once();
    drain_loop_events();
    flush_monitors(false);
    // The ring holds 8192 records: 8 s at 1 kHz, about 0.1 s in fast virtual time.
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

bool Telemetry::drain_once() {
  rt::Sequenced<SampleRecord> s;
  int n = 0;
  const std::lock_guard lock(mutex_);
  while (n < 4096 && session_.samples().pop(s)) {
    if (have_seq_ && s.seq > last_seq_ + 1) gaps_.fetch_add(s.seq - last_seq_ - 1);
    last_seq_ = s.seq;
    have_seq_ = true;
    feed(s.value);
    ++n;
  }
  return n > 0;
}

void Telemetry::feed(const SampleRecord& r) {
  records_.fetch_add(1, std::memory_order_relaxed);
  float peak = 0;
  for (float v : r.valve) peak = std::max(peak, std::abs(v));
  last_max_valve_.store(peak, std::memory_order_relaxed);
  const double fs = session_.rig().fs_hz;
  for (Monitor& m : monitors_) {
    if (!m.started) {
      m.started = true;
      m.next_tick = r.tick;
      if (m.request.duration_s) {
        m.end_tick = r.tick + static_cast<std::uint64_t>(std::llround(*m.request.duration_s * fs));
      }
    }
    if (m.end_tick != 0 && r.tick >= m.end_tick) continue;
    if (r.tick < m.next_tick) continue;
    m.next_tick = r.tick + m.request.decimation;
    json values = json::array();
    for (const auto& sig : m.request.signals) values.push_back(sig.value(r));
    m.batch += event_line("sample", {{"tick", r.tick}, {"t_s", r.time_s}, {"values", values}});
    ++m.sent;
  }
}

void Telemetry::flush_monitors(bool final_pass) {
  const std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  for (auto it = monitors_.begin(); it != monitors_.end();) {
    Monitor& m = *it;
    if (m.wall_end == std::chrono::steady_clock::time_point{} && m.request.duration_s) {
      m.wall_end = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(*m.request.duration_s));
    }
    const bool rig_done = m.end_tick != 0 && m.next_tick >= m.end_tick;
    const bool wall_done = m.request.duration_s && now >= m.wall_end;
    const bool done = final_pass || rig_done || wall_done;
    if (done) m.batch += event_line("monitor_end", {{"samples", m.sent}});
    bool alive = true;
    if (!m.batch.empty()) {
      alive = server_.send(m.request.connection, std::move(m.batch));
      m.batch.clear();
    }
    if (done && alive) server_.set_streaming(m.request.connection, false);
    it = (done || !alive) ? monitors_.erase(it) : std::next(it);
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
