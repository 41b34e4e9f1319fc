#include "daemon/web/scope_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shake::web {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

ScopeEnvelope::ScopeEnvelope(std::string name, std::vector<std::string> signals,
                             std::int64_t bucket_ticks)
    : name_(std::move(name)),
      signals_(std::move(signals)),
      bucket_ticks_(std::max<std::int64_t>(1, bucket_ticks)) {}

void ScopeEnvelope::add(std::uint64_t tick, double t_s,
                        const std::vector<std::optional<double>>& values) {
  const std::uint64_t bucket = tick / static_cast<std::uint64_t>(bucket_ticks_);
  if (bucket_ && *bucket_ != bucket) {
    const bool gap = bucket > *bucket_ + 1;
    close_bucket();
    // Buckets missing (samples lost, or the rig stood still): an empty bucket, drawn as a
    // break in the trace rather than a line across what was not seen.
    if (gap) {
      Bucket hole;
      hole.t_s = done_.back().t_s + static_cast<double>(bucket_ticks_) * tick_s_;
      hole.min.assign(signals_.size(), kNaN);
      hole.max.assign(signals_.size(), kNaN);
      done_.push_back(std::move(hole));
    }
  }
  if (last_tick_ && tick > *last_tick_ && t_s > last_t_s_) {
    tick_s_ = (t_s - last_t_s_) / static_cast<double>(tick - *last_tick_);
  }
  last_tick_ = tick;
  last_t_s_ = t_s;
  if (!bucket_) {
    bucket_ = bucket;
    filling_.t_s = t_s;
    filling_.min.assign(signals_.size(), kNaN);
    filling_.max.assign(signals_.size(), kNaN);
  }
  const std::size_t n = std::min(values.size(), signals_.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!values[i] || !std::isfinite(*values[i])) continue;
    const double v = *values[i];
    double& lo = filling_.min[i];
    double& hi = filling_.max[i];
    lo = std::isnan(lo) ? v : std::min(lo, v);
    hi = std::isnan(hi) ? v : std::max(hi, v);
  }
}

void ScopeEnvelope::close_bucket() {
  done_.push_back(std::move(filling_));
  filling_ = Bucket{};
  bucket_.reset();
  while (done_.size() > kMaxPending) {
    done_.pop_front();
    ++dropped_;
  }
}

std::optional<nlohmann::json> ScopeEnvelope::take_frame() {
  if (done_.empty()) return std::nullopt;
  nlohmann::json t = nlohmann::json::array();
  nlohmann::json mins = nlohmann::json::array();
  nlohmann::json maxs = nlohmann::json::array();
  for (std::size_t s = 0; s < signals_.size(); ++s) {
    mins.push_back(nlohmann::json::array());
    maxs.push_back(nlohmann::json::array());
  }
  for (const Bucket& b : done_) {
    t.push_back(b.t_s);
    for (std::size_t s = 0; s < signals_.size(); ++s) {
      mins[s].push_back(number_or_null(b.min[s]));
      maxs[s].push_back(number_or_null(b.max[s]));
    }
  }
  done_.clear();
  return nlohmann::json{{"type", "scope"},
                        {"scope", name_},
                        {"signals", signals_},
                        {"bucket_ticks", bucket_ticks_},
                        {"t", std::move(t)},
                        {"min", std::move(mins)},
                        {"max", std::move(maxs)},
                        {"lost_daemon", lost_daemon_},
                        {"dropped_console", dropped_}};
}

}  // namespace shake::web
