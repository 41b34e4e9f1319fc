// The replies the socket thread gives at once (besides status): subscribe, monitor, set,
// stop, abort.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct SubscribeReply {
  bool subscribed = true;
  std::string state{};

  bool operator==(const SubscribeReply&) const = default;
  static constexpr const char* kTypeName = "SubscribeReply";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("subscribed", &SubscribeReply::subscribed, Required, "true"),
                      field("state", &SubscribeReply::state, Required, "the state now")};
  }
};

struct MonitorReply {
  std::vector<std::string> signals{};
  double rate_hz = 0;
  std::uint64_t decimation = 1;

  bool operator==(const MonitorReply&) const = default;
  static constexpr const char* kTypeName = "MonitorReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = MonitorReply;
    return std::tuple{
        field("signals", &R::signals, Required, "the signals, in the order of `values`"),
        field("rate_hz", &R::rate_hz, Required, "the stream's rate: the loop's / decimation"),
        field("decimation", &R::decimation, Required, "every n-th tick is a sample")};
  }
};

struct SetReply {
  std::string path{};
  double value = 0;
  double old = 0;
  std::string applies{};

  bool operator==(const SetReply&) const = default;
  static constexpr const char* kTypeName = "SetReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = SetReply;
    return std::tuple{field("path", &R::path, Required, "the setting"),
                      field("value", &R::value, Required, "its new value"),
                      field("old", &R::old, Required, "its value before"),
                      field("applies", &R::applies, Required, "`now` or `to the next run`")};
  }
};

struct StopReply {
  std::optional<std::string> stopping{};

  bool operator==(const StopReply&) const = default;
  static constexpr const char* kTypeName = "StopReply";
  static constexpr auto fields() {
    return std::tuple{field("stopping", &StopReply::stopping, Presence::Nullable,
                            "the job that ends with a ramp-down")};
  }
};

struct AbortReply {
  std::optional<std::string> aborted{};

  bool operator==(const AbortReply&) const = default;
  static constexpr const char* kTypeName = "AbortReply";
  static constexpr auto fields() {
    return std::tuple{
        field("aborted", &AbortReply::aborted, Presence::Nullable, "the job that was aborted")};
  }
};

}  // namespace shake::protocol
