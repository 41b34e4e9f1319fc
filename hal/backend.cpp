#include "hal/backend.hpp"

#include "hal/monotonic_ns.hpp"

#include <cstring>
#include <exception>

namespace shake::hal {

const char* state_name(State s) {
  switch (s) {
    case State::Unconfigured:
      return "unconfigured";
    case State::Inactive:
      return "inactive";
    case State::Active:
      return "active";
    case State::Error:
      return "error";
  }
  return "?";
}

std::string Backend::last_error() const {
  if (rt_error_set_.load(std::memory_order_acquire)) {
    std::string message(rt_error_.data());
    const std::string detail = describe_rt_failure();
    if (!detail.empty()) message += ": " + detail;
    return message;
  }
  return error_;
}

IoStats Backend::io_stats() const {
  IoStats s;
  s.ticks = io_ticks_.load(std::memory_order_relaxed);
  s.last_us = static_cast<double>(io_last_ns_.load(std::memory_order_relaxed)) / 1e3;
  s.max_us = static_cast<double>(io_max_ns_.load(std::memory_order_relaxed)) / 1e3;
  const auto sum = static_cast<double>(io_sum_ns_.load(std::memory_order_relaxed));
  s.avg_us = s.ticks == 0 ? 0.0 : sum / static_cast<double>(s.ticks) / 1e3;
  s.ioctls_per_tick = io_ioctls_.load(std::memory_order_relaxed);
  return s;
}

void Backend::publish_io(std::int64_t write_ns) noexcept {
  const std::int64_t total = tick_read_ns_ + write_ns;
  io_last_ns_.store(total, std::memory_order_relaxed);
  if (total > io_max_ns_.load(std::memory_order_relaxed)) {
    io_max_ns_.store(total, std::memory_order_relaxed);
  }
  io_sum_ns_.fetch_add(total, std::memory_order_relaxed);
  io_ioctls_.store(tick_ioctls_, std::memory_order_relaxed);
  io_ticks_.fetch_add(1, std::memory_order_relaxed);
  tick_read_ns_ = 0;
  tick_ioctls_ = 0;
}

void Backend::fail_rt(const char* message) noexcept {
  if (!rt_error_set_.load(std::memory_order_relaxed)) {
    std::strncpy(rt_error_.data(), message, rt_error_.size() - 1);
    rt_error_set_.store(true, std::memory_order_release);
  }
  // Reported, not acted on: what the valves and the hydraulics do now is the station's
  // decision (an io_error cuts the hydraulics and nulls the valves in the same tick).
  state_.store(State::Error, std::memory_order_release);
}

std::optional<std::string> Backend::configure(const config::RigConfig& rig) {
  const State s = state();
  if (s == State::Active) return error_ = "configure: deactivate the backend first";
  rt_error_set_.store(false, std::memory_order_relaxed);
  std::optional<std::string> err;
  try {
    do_release();
    names_.clear();
    err = do_configure(rig, names_);
    if (!err && static_cast<int>(names_.size()) > kMaxActuators) {
      err = "configure: " + std::to_string(names_.size()) + " actuators, at most " +
            std::to_string(kMaxActuators) + " fit a frame";
    }
  } catch (const std::exception& e) {
    err = std::string("configure: ") + e.what();
  }
  if (err) {
    try {
      do_release();
    } catch (...) {
    }
    names_.clear();
    error_ = *err;
    state_.store(State::Unconfigured, std::memory_order_release);
    return err;
  }
  error_.clear();
  tick_ioctls_ = 0;
  io_ticks_.store(0, std::memory_order_relaxed);
  io_max_ns_.store(0, std::memory_order_relaxed);
  io_sum_ns_.store(0, std::memory_order_relaxed);
  state_.store(State::Inactive, std::memory_order_release);
  return std::nullopt;
}

std::optional<std::string> Backend::activate() {
  if (state() != State::Inactive) {
    return error_ = std::string("activate: backend is ") + state_name(state()) + ", not inactive";
  }
  try {
    if (auto err = do_activate()) return error_ = *err;
  } catch (const std::exception& e) {
    return error_ = std::string("activate: ") + e.what();
  }
  state_.store(State::Active, std::memory_order_release);
  return std::nullopt;
}

std::optional<std::string> Backend::deactivate() {
  if (state() != State::Active) {
    return error_ = std::string("deactivate: backend is ") + state_name(state()) + ", not active";
  }
  state_.store(State::Inactive, std::memory_order_release);
  do_hold_null();
  return std::nullopt;
}

PeriodWait Backend::wait_next_period() noexcept {
  const State s = state();
  if (s != State::Inactive && s != State::Active) return {};
  try {
    const PeriodWait w = do_wait_next_period();
    if (w.failed) fail_rt("pacing: the board's hardware-timed scan failed");
    return w.failed ? PeriodWait{false, true, false, 0} : w;
  } catch (const std::exception& e) {
    fail_rt(e.what());
  } catch (...) {
    fail_rt("pacing: unknown exception");
  }
  return {false, true, false, 0};
}

IoStatus Backend::read(SensorFrame& frame) noexcept {
  const State s = state();
  if (s != State::Inactive && s != State::Active) return IoStatus::Error;
  try {
    frame.actuators = static_cast<int>(names_.size());
    const std::int64_t start = monotonic_ns();
    const IoStatus st = do_read(frame);
    tick_read_ns_ = monotonic_ns() - start;
    if (st != IoStatus::Ok) fail_rt("read: sensor input failed");
    return st;
  } catch (const std::exception& e) {
    fail_rt(e.what());
  } catch (...) {
    fail_rt("read: unknown exception");
  }
  return IoStatus::Error;
}

IoStatus Backend::write(const CommandFrame& frame) noexcept {
  const State s = state();
  if (s == State::Unconfigured) return IoStatus::Error;
  const int n = static_cast<int>(names_.size());
  const bool shape_ok = frame.actuators == n;
  // Error keeps the outputs the station's: it commands null and no pressure once it has seen
  // the error (ServoStation), and a write that still reaches the boards carries that out.
  const bool live = outputs_live() && shape_ok;
  try {
    const std::int64_t start = monotonic_ns();
    const IoStatus st = do_write(live ? frame.valve : null_valves_, n);
    publish_io(monotonic_ns() - start);
    if (st != IoStatus::Ok) fail_rt("write: valve output failed");
    if (s == State::Error || !shape_ok) return IoStatus::Error;
    return st;
  } catch (const std::exception& e) {
    fail_rt(e.what());
  } catch (...) {
    fail_rt("write: unknown exception");
  }
  return IoStatus::Error;
}

}  // namespace shake::hal
