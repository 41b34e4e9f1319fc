// A live scope's data: the daemon's full-rate monitor samples reduced to min/max envelopes of
// a fixed number of ticks (e.g. 10 ticks = 100 buckets per second of rig time at 1 kHz), so
// that a screen gets what it can draw and no peak is lost between the points it draws.
#pragma once

#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace shake::web {

class ScopeEnvelope {
 public:
  /// Buckets kept for the next frame; older ones are dropped and counted (a page that is not
  /// served in time loses the oldest of its view, not the console's memory).
  static constexpr std::size_t kMaxPending = 20000;

  ScopeEnvelope(std::string name, std::vector<std::string> signals, std::int64_t bucket_ticks);

  /// One sample on the monitor's grid: the servo tick, its rig time, a value per signal
  /// (nullopt: the daemon sent null, e.g. a reference outside a control run).
  void add(std::uint64_t tick, double t_s, const std::vector<std::optional<double>>& values);
  /// Samples the daemon's stream lost (its `gap` events), shown with the next frame.
  void add_lost(std::uint64_t samples) { lost_daemon_ += samples; }

  /// The buckets completed since the last take (JSON: name, signals, t, min, max per signal
  /// and bucket, lost counts), or nullopt when there is none; closes nothing still filling.
  std::optional<nlohmann::json> take_frame();
  [[nodiscard]] const std::vector<std::string>& signals() const { return signals_; }
  [[nodiscard]] std::int64_t bucket_ticks() const { return bucket_ticks_; }
  [[nodiscard]] std::uint64_t lost_daemon() const { return lost_daemon_; }
  [[nodiscard]] std::uint64_t dropped_buckets() const { return dropped_; }

 private:
  struct Bucket {
    double t_s = 0;
    std::vector<double> min;  ///< NaN: no value in the bucket
    std::vector<double> max;
  };
  void close_bucket();

  std::string name_;
  std::vector<std::string> signals_;
  std::int64_t bucket_ticks_;
  std::optional<std::uint64_t> bucket_;  ///< tick / bucket_ticks of the bucket filling
  Bucket filling_;
  std::deque<Bucket> done_;
  std::optional<std::uint64_t> last_tick_;
  double last_t_s_ = 0;
  double tick_s_ = 1e-3;  ///< the rig's tick, measured from the samples
  std::uint64_t lost_daemon_ = 0;
  std::uint64_t dropped_ = 0;
};

}  // namespace shake::web
