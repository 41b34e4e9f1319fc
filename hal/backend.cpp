#include "hal/backend.hpp"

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
  if (rt_error_set_.load(std::memory_order_acquire)) return std::string(rt_error_.data());
  return error_;
}

void Backend::fail_rt(const char* message) noexcept {
  if (!rt_error_set_.load(std::memory_order_relaxed)) {
    std::strncpy(rt_error_.data(), message, rt_error_.size() - 1);
    rt_error_set_.store(true, std::memory_order_release);
  }
  state_.store(State::Error, std::memory_order_release);
  do_hold_null();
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

IoStatus Backend::read(SensorFrame& frame) noexcept {
  const State s = state();
  if (s != State::Inactive && s != State::Active) return IoStatus::Error;
  try {
    frame.actuators = static_cast<int>(names_.size());
    const IoStatus st = do_read(frame);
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
  const bool live = s == State::Active && shape_ok;
  try {
    const IoStatus st = do_write(live ? frame.valve : null_valves_, n);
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
