// What a client sees of one `monitor` stream of the real daemon, checked line by line: every
// line complete JSON, samples on the stream's tick grid, each jump in the grid explained by a
// gap line before it, and the totals of `monitor_end` equal to what arrived.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "support/unix_client.hpp"

namespace shake::test {

/// 45 signals of the bare rig (16 displacements, 16 valve commands, the six channels' drive
/// and response, the supply pressure): the heaviest stream an operator's display asks for.
inline std::vector<std::string> forty_five_signals() {
  std::vector<std::string> s;
  for (const char* what : {"displacement", "valve"}) {
    for (const char* table : {"T1", "T2"}) {
      for (const char* a : {"Z1", "Z2", "Z3", "Z4", "X1", "X2", "Y1", "Y2"}) {
        s.push_back(std::string(table) + "_" + a + "." + what);
      }
    }
  }
  for (const char* what : {"drive", "response"}) {
    for (const char* c : {"X1", "Y1", "Z1", "X2", "Y2", "Z2"})
      s.push_back(std::string(c) + "." + what);
  }
  s.push_back("supply_pressure");
  return s;
}

/// A field of /proc/<pid>/status in KiB (VmRSS: resident now; VmHWM: the peak), or 0.
inline std::uint64_t proc_status_kib(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0)
      return std::strtoull(line.c_str() + field.size() + 1, nullptr, 10);
  }
  return 0;
}

class StreamCheck {
 public:
  explicit StreamCheck(std::uint64_t decimation, std::size_t values)
      : decimation_(decimation), values_(values) {}

  /// One received line (without its newline).
  void line(const std::string& l) {
    ++lines_;
    if (l.rfind(R"({"event":"sample",)", 0) == 0 && l.size() > 2 &&
        l.compare(l.size() - 2, 2, "]}") == 0) {
      sample(l);
      return;
    }
    const nlohmann::json j = nlohmann::json::parse(l, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      errors.push_back("not a complete JSON line: " + l.substr(0, 120));
      return;
    }
    const std::string event = j.value("event", "");
    if (event == "sample") {
      sample(l);
    } else if (event == "gap") {
      gap(j);
    } else if (event == "monitor_end") {
      if (ended) errors.push_back("a second monitor_end");
      ended = true;
      end = j;
    } else if (!j.contains("ok")) {
      errors.push_back("unexpected line: " + l.substr(0, 120));
    }
  }

  /// The end line's totals against what arrived.
  void check_totals() {
    if (!ended) {
      errors.push_back("no monitor_end");
      return;
    }
    if (end.value("samples", std::uint64_t{0}) != samples)
      errors.push_back("monitor_end says " + end["samples"].dump() + " samples, " +
                       std::to_string(samples) + " arrived");
    if (end.value("gaps", std::uint64_t{0}) != gap_lines)
      errors.push_back("monitor_end says " + end["gaps"].dump() + " gaps, " +
                       std::to_string(gap_lines) + " arrived");
    if (end.value("lost", std::uint64_t{0}) != gap_samples)
      errors.push_back("monitor_end says " + end["lost"].dump() + " lost, the gap lines " +
                       std::to_string(gap_samples));
    if (end.value("lost_ring", std::uint64_t{0}) != gap_ring ||
        end.value("lost_client", std::uint64_t{0}) != gap_client)
      errors.push_back("monitor_end's causes differ from the gap lines': " + end.dump());
  }

  std::uint64_t lines_ = 0, samples = 0, gap_lines = 0, gap_samples = 0, gap_ring = 0,
                gap_client = 0;
  std::uint64_t first_tick = 0, last_tick = 0;
  bool ended = false;
  nlohmann::json end;
  std::vector<std::string> errors;

 private:
  void sample(const std::string& l) {
    const auto at = l.find(R"("tick":)");
    if (at == std::string::npos) {
      errors.push_back("a sample without a tick: " + l.substr(0, 120));
      return;
    }
    const std::uint64_t tick = std::strtoull(l.c_str() + at + 7, nullptr, 10);
    if (samples + gap_samples == 0) {
      first_tick = tick;
    } else {
      // The grid: the next sample is `decimation` ticks on, or a gap line said how many were lost.
      const std::uint64_t expected = expected_next_;
      if (tick != expected) {
        errors.push_back("sample at tick " + std::to_string(tick) + ", expected " +
                         std::to_string(expected));
      }
    }
    if (samples % 97 == 0) {  // a spot check of the whole line
      const nlohmann::json j = nlohmann::json::parse(l, nullptr, false);
      if (j.is_discarded() || j["values"].size() != values_)
        errors.push_back("bad sample line: " + l.substr(0, 120));
    }
    last_tick = tick;
    expected_next_ = tick + decimation_;
    ++samples;
  }
  void gap(const nlohmann::json& j) {
    const auto n = j.value("samples", std::uint64_t{0});
    const auto from = j.value("from_tick", std::uint64_t{0});
    if (samples + gap_samples == 0) {
      first_tick = from;
    } else if (from != expected_next_) {
      errors.push_back("gap from tick " + std::to_string(from) + ", expected " +
                       std::to_string(expected_next_));
    }
    if (n == 0 || j.value("ticks", std::uint64_t{0}) != n * decimation_ ||
        j.value("ring", std::uint64_t{0}) + j.value("client", std::uint64_t{0}) != n) {
      errors.push_back("inconsistent gap line: " + j.dump());
    }
    gap_ring += j.value("ring", std::uint64_t{0});
    gap_client += j.value("client", std::uint64_t{0});
    gap_samples += n;
    ++gap_lines;
    expected_next_ = from + n * decimation_;
  }

  std::uint64_t decimation_;
  std::size_t values_;
  std::uint64_t expected_next_ = 0;
};

inline nlohmann::json monitor_request(double rate_hz,
                                      std::optional<double> duration_s = std::nullopt,
                                      std::vector<std::string> signals = forty_five_signals()) {
  nlohmann::json r = {{"cmd", "monitor"}, {"signals", signals}, {"rate_hz", rate_hz}};
  if (duration_s) r["duration_s"] = *duration_s;
  return r;
}

/// Reads `c` until monitor_end (or the connection ends, or `timeout`) into `check`.
inline void read_stream(UnixClient& c, StreamCheck& check,
                        std::chrono::milliseconds timeout = std::chrono::seconds(60),
                        std::chrono::milliseconds per_line = std::chrono::seconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!check.ended && std::chrono::steady_clock::now() < deadline) {
    const auto line = c.read_line(per_line);
    if (!line) break;
    check.line(*line);
  }
}

inline std::string report(const StreamCheck& s) {
  std::string r = std::to_string(s.samples) + " samples, " + std::to_string(s.gap_lines) +
                  " gaps (" + std::to_string(s.gap_ring) + " lost by the ring, " +
                  std::to_string(s.gap_client) + " by the client's buffer)";
  for (std::size_t i = 0; i < std::min<std::size_t>(5, s.errors.size()); ++i) {
    r += "\n  " + s.errors[i];
  }
  return r;
}

}  // namespace shake::test
