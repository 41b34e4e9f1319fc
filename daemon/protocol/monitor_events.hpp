// The lines of a `monitor` stream: a sample of the chosen signals, a gap (samples lost, and
// by whom), the stream's end with its totals. The telemetry thread writes samples and gaps
// by hand for speed (daemon/core/monitor_stream.cpp: its keys are checked against these
// lists when it compiles); the types are how the lines read, and how the docs show them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct SampleEvent {
  std::uint64_t tick = 0;
  double t_s = 0;
  std::vector<std::optional<double>> values{};

  bool operator==(const SampleEvent&) const = default;
  static constexpr const char* kEvent = "sample";
  static constexpr const char* kTypeName = "SampleEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = SampleEvent;
    return std::tuple{
        field("tick", &E::tick, Required, "the servo tick, on the stream's grid"),
        field("t_s", &E::t_s, Required, "its rig time"),
        field("values", &E::values, Required,
              "one per signal, in the order asked (non-finite: null; servo_mode and run_index "
              "integers)")};
  }
};

struct GapEvent {
  std::uint64_t from_tick = 0;
  std::uint64_t ticks = 0;
  std::uint64_t samples = 0;
  std::uint64_t ring = 0;
  std::uint64_t client = 0;

  bool operator==(const GapEvent&) const = default;
  static constexpr const char* kEvent = "gap";
  static constexpr const char* kTypeName = "GapEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = GapEvent;
    return std::tuple{
        field("from_tick", &E::from_tick, Required, "the first grid tick missing"),
        field("ticks", &E::ticks, Required, "ticks [from_tick, from_tick + ticks) are missing"),
        field("samples", &E::samples, Required, "samples missing: ticks / decimation"),
        field("ring", &E::ring, Required, "of them dropped by the servo thread's sample ring"),
        field("client", &E::client, Required, "of them that found the connection's buffer full")};
  }
};

struct MonitorEndEvent {
  std::uint64_t samples = 0;
  std::uint64_t lost = 0;
  std::uint64_t lost_ring = 0;
  std::uint64_t lost_client = 0;
  std::uint64_t gaps = 0;
  std::string reason{};

  bool operator==(const MonitorEndEvent&) const = default;
  static constexpr const char* kEvent = "monitor_end";
  static constexpr const char* kTypeName = "MonitorEndEvent";
  static constexpr auto fields() {
    using enum Presence;
    using E = MonitorEndEvent;
    return std::tuple{
        field("samples", &E::samples, Required, "sample lines sent"),
        field("lost", &E::lost, Required, "samples lost: lost_ring + lost_client"),
        field("lost_ring", &E::lost_ring, Required, "lost by the sample ring"),
        field("lost_client", &E::lost_client, Required, "lost to the connection's full buffer"),
        field("gaps", &E::gaps, Required, "gap lines sent"),
        field("reason", &E::reason, Required, "duration or shutdown")};
  }
};

}  // namespace shake::protocol
