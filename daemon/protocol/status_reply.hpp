// The `status` reply: the state, the hydraulics, the servo loop's timing, the current job and
// what is loaded. Answered on the socket thread from what the servo thread published.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/fault_detail.hpp"
#include "daemon/protocol/job_events.hpp"
#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

struct RunPosition {
  std::uint32_t id = 0;
  std::int64_t index = 0;

  bool operator==(const RunPosition&) const = default;
  static constexpr const char* kTypeName = "RunPosition";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("id", &RunPosition::id, Required, "the run's number (from 1)"),
                      field("index", &RunPosition::index, Required, "the sample it plays")};
  }
};

/// A duration's statistics in microseconds (the unit cyclictest reports).
struct LatencyUs {
  double min = 0;
  double avg = 0;
  double p99 = 0;
  double max = 0;

  bool operator==(const LatencyUs&) const = default;
  static constexpr const char* kTypeName = "LatencyUs";
  static constexpr auto fields() {
    using enum Presence;
    using L = LatencyUs;
    return std::tuple{field("min", &L::min, Required, "us"), field("avg", &L::avg, Required, "us"),
                      field("p99", &L::p99, Required, "us, the 99th percentile"),
                      field("max", &L::max, Required, "us")};
  }
};

struct IoTimes {
  double last = 0;
  double avg = 0;
  double max = 0;

  bool operator==(const IoTimes&) const = default;
  static constexpr const char* kTypeName = "IoTimes";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("last", &IoTimes::last, Required, "us, the last tick's"),
                      field("avg", &IoTimes::avg, Required, "us"),
                      field("max", &IoTimes::max, Required, "us")};
  }
};

/// What the backend's read and write cost the servo tick.
struct IoStatus {
  std::uint32_t ioctls_per_tick = 0;
  IoTimes io_us{};

  bool operator==(const IoStatus&) const = default;
  static constexpr const char* kTypeName = "IoStatus";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("ioctls_per_tick", &IoStatus::ioctls_per_tick, Required,
                            "system calls into the driver in the last tick"),
                      field("io_us", &IoStatus::io_us, Required, "the read + write of a tick")};
  }
};

struct LoopStatus {
  std::uint64_t ticks = 0;
  std::uint64_t missed = 0;
  std::uint64_t consecutive_missed = 0;
  std::uint64_t max_consecutive_missed = 0;
  LatencyUs wakeup_us{};
  LatencyUs compute_us{};
  bool fault = false;
  IoStatus io{};

  bool operator==(const LoopStatus&) const = default;
  static constexpr const char* kTypeName = "LoopStatus";
  static constexpr auto fields() {
    using enum Presence;
    using L = LoopStatus;
    return std::tuple{
        field("ticks", &L::ticks, Required, "ticks executed"),
        field("missed", &L::missed, Required, "periods skipped because a tick ended late"),
        field("consecutive_missed", &L::consecutive_missed, Always,
              "the current run of missed periods"),
        field("max_consecutive_missed", &L::max_consecutive_missed, Always,
              "the longest run of missed periods"),
        field("wakeup_us", &L::wakeup_us, Required, "wake-up latency: now - scheduled"),
        field("compute_us", &L::compute_us, Always, "the tick's work: end - wake-up"),
        field("fault", &L::fault, Always, "the `deadline` fault is latched"),
        field("io", &L::io, Always, "the backend's cost")};
  }
};

struct SampleCounts {
  std::uint64_t records = 0;
  std::uint64_t gaps = 0;

  bool operator==(const SampleCounts&) const = default;
  static constexpr const char* kTypeName = "SampleCounts";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{
        field("records", &SampleCounts::records, Required, "sample records the telemetry took"),
        field("gaps", &SampleCounts::gaps, Required, "records the sample ring dropped")};
  }
};

struct CurrentReference {
  std::string source{};
  std::int64_t samples = 0;
  double duration_s = 0;

  bool operator==(const CurrentReference&) const = default;
  static constexpr const char* kTypeName = "CurrentReference";
  static constexpr auto fields() {
    using enum Presence;
    using L = CurrentReference;
    return std::tuple{field("source", &L::source, Required, "the file it came from"),
                      field("samples", &L::samples, Required, "at the rig's rate"),
                      field("duration_s", &L::duration_s, Required, "s")};
  }
};

struct CurrentFrf {
  std::string source{};
  std::int64_t lines = 0;

  bool operator==(const CurrentFrf&) const = default;
  static constexpr const char* kTypeName = "CurrentFrf";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{
        field("source", &CurrentFrf::source, Required, "`identified` or the file it came from"),
        field("lines", &CurrentFrf::lines, Required, "frequency lines")};
  }
};

struct CurrentDrive {
  std::string source{};

  bool operator==(const CurrentDrive&) const = default;
  static constexpr const char* kTypeName = "CurrentDrive";
  static constexpr auto fields() {
    return std::tuple{field("source", &CurrentDrive::source, Presence::Required,
                            "the run file of the campaign or iterate that made it")};
  }
};

/// Who asked: what the daemon knows of the connection's peer (SO_PEERCRED).
struct ClientInfo {
  std::string user{};
  std::uint32_t uid = 0;
  bool motion = false;

  bool operator==(const ClientInfo&) const = default;
  static constexpr const char* kTypeName = "ClientInfo";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("user", &ClientInfo::user, Required, "the peer's login name"),
                      field("uid", &ClientInfo::uid, Required, "the peer's uid"),
                      field("motion", &ClientInfo::motion, Required,
                            "the peer may send the commands that move the table")};
  }
};

struct StatusReply {
  std::string state{};
  std::string hydraulics{};
  std::optional<std::string> job{};
  std::optional<std::string> file_job{};
  std::optional<std::string> fault{};
  std::optional<FaultDetail> fault_detail{};
  std::uint64_t warnings = 0;
  std::optional<FaultDetail> last_warning{};
  std::string supply_stage{};
  std::string servo_mode{};
  std::string rig{};
  std::string previous_exit{};
  bool virtual_time = false;
  std::uint64_t tick = 0;
  double time_s = 0;
  double supply_pressure_mpa = 0;
  std::optional<RunPosition> run{};
  LoopStatus loop{};
  std::optional<std::string> backend_error{};
  std::optional<SampleCounts> samples{};
  std::optional<CurrentReference> reference{};
  std::optional<CurrentFrf> frf{};
  std::optional<CurrentDrive> drive{};
  std::optional<JobEvent> last_job{};
  std::optional<ClientInfo> client{};
  std::string data_dir{};
  double fs_hz = 0;
  std::vector<std::string> channels{};
  std::vector<std::string> channel_units{};
  std::vector<std::string> actuators{};

  bool operator==(const StatusReply&) const = default;
  static constexpr const char* kTypeName = "StatusReply";
  static constexpr auto fields() {
    using enum Presence;
    using S = StatusReply;
    return std::tuple{
        field("state", &S::state, Required, "the daemon's state (States, above)"),
        field("hydraulics", &S::hydraulics, Required, "off, low or high"),
        field("job", &S::job, Nullable, "the job thread's job"),
        field("file_job", &S::file_job, Nullable, "the file thread's job"),
        field("fault", &S::fault, Nullable, "the latched fault's code"),
        field("fault_detail", &S::fault_detail, Nullable, "the latched fault, whole"),
        field("warnings", &S::warnings, Always, "warnings (indicate-level crossings) so far"),
        field("last_warning", &S::last_warning, Nullable, "the last of them"),
        field("supply_stage", &S::supply_stage, Always,
              "off, low or high: the supply's stage, as measured"),
        field("servo_mode", &S::servo_mode, Required,
              "off, hold, drive, fade-out, abort or open-loop"),
        field("rig", &S::rig, Always, "the rig's name"),
        field("previous_exit", &S::previous_exit, Always,
              "how the daemon last stopped: clean, signal NAME, watchdog, crash or unknown"),
        field("virtual_time", &S::virtual_time, Required,
              "the rig runs in virtual time (a simulated rig, as fast as it computes)"),
        field("tick", &S::tick, Required, "the servo tick"),
        field("time_s", &S::time_s, Required, "the rig time"),
        field("supply_pressure_mpa", &S::supply_pressure_mpa, Required, "MPa, measured"),
        field("run", &S::run, Nullable, "the run playing"),
        field("loop", &S::loop, Required, "the servo loop's timing"),
        field("backend_error", &S::backend_error, Optional,
              "with an `io_error` fault: the board, keys and driver's message"),
        field("samples", &S::samples, Optional, "the telemetry's sample records"),
        field("reference", &S::reference, Nullable, "the reference loaded"),
        field("frf", &S::frf, Nullable, "the FRF in use"),
        field("drive", &S::drive, Nullable, "the drive `play` plays"),
        field("last_job", &S::last_job, Nullable,
              "how the last job ended, as its `job` event said"),
        field("client", &S::client, Optional,
              "the connection's peer and whether it may move the table"),
        field("data_dir", &S::data_dir, Always,
              "where campaigns and responses go (daemon.data_dir)"),
        field("fs_hz", &S::fs_hz, Always, "the servo loop's rate (rig.fs_hz)"),
        field("channels", &S::channels, Always, "the iterated channels, in the order of the rig"),
        field("channel_units", &S::channel_units, Always,
              "each channel's unit: g, or rad/s^2 for a rotation"),
        field("actuators", &S::actuators, Always, "the actuators, in the order of the rig")};
  }
};

}  // namespace shake::protocol
