// Cost of the monitor fan-out per servo tick: sample lines of 45 signals (16 displacements, 16
// valve commands, the six channels' drive and response, the supply pressure) as the telemetry
// thread writes them, against the formatting it replaced (a nlohmann::json array per sample,
// dumped through an event object).
//   build/bench/bench_monitor_fanout --benchmark_repetitions=9 --benchmark_report_aggregates_only
// The time is per record (one servo tick) for all the clients: at 1 kHz the telemetry thread
// has 1000 us per tick, and in virtual time the rig brings tens of records per millisecond.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon/core/monitor_stream.hpp"

namespace {

using shake::daemon::MonitorSpec;
using shake::daemon::MonitorStream;
using shake::daemon::SampleRecord;
using shake::daemon::SignalRef;
using K = SignalRef::Kind;
using nlohmann::json;

constexpr std::size_t kFlushBytes = 16 * 1024;  // as the telemetry thread hands batches over

std::vector<SignalRef> forty_five_signals() {
  std::vector<SignalRef> s;
  for (std::size_t i = 0; i < 16; ++i) s.push_back({K::Displacement, i});
  for (std::size_t i = 0; i < 16; ++i) s.push_back({K::Valve, i});
  for (std::size_t c = 0; c < 6; ++c) s.push_back({K::Drive, c});
  for (std::size_t c = 0; c < 6; ++c) s.push_back({K::Response, c});
  s.push_back({K::Supply, 0});
  return s;
}

/// Records whose values move every tick, at the rig's magnitudes.
std::vector<SampleRecord> records() {
  std::vector<SampleRecord> out(4096);
  for (std::size_t k = 0; k < out.size(); ++k) {
    SampleRecord& r = out[k];
    for (std::size_t i = 0; i < 16; ++i) {
      const double s = std::sin(1e-3 * static_cast<double>(k + 7 * i));
      r.displacement_m[i] = static_cast<float>(0.01 * s);
      r.valve[i] = static_cast<float>(0.2 * s);
    }
    for (std::size_t c = 0; c < 6; ++c) {
      const double s = std::sin(2e-3 * static_cast<double>(k + 11 * c));
      r.drive_m[c] = static_cast<float>(0.01 * s);
      r.response_g[c] = static_cast<float>(0.3 * s);
    }
    r.supply_pressure_pa = 2.5e7F + static_cast<float>(k % 100);
  }
  return out;
}

/// Record k of an endless run: ticks go on, values repeat every 4096 ticks.
SampleRecord at(const std::vector<SampleRecord>& recs, std::size_t k) {
  SampleRecord r = recs[k % recs.size()];
  r.tick = 1'000'000 + k;
  r.time_s = static_cast<double>(r.tick) * 1e-3;
  return r;
}

// What the telemetry thread did before: one JSON array and one event object per sample.
void BM_SampleLines_NlohmannJson(benchmark::State& state) {
  const auto clients = static_cast<std::size_t>(state.range(0));
  const auto signals = forty_five_signals();
  const auto recs = records();
  std::vector<std::string> batches(clients);
  std::size_t bytes = 0, k = 0;
  for (auto _ : state) {
    const SampleRecord r = at(recs, k++);
    for (std::string& batch : batches) {
      json values = json::array();
      for (const auto& sig : signals) values.push_back(sig.value(r));
      json line = {{"tick", r.tick}, {"t_s", r.time_s}, {"values", values}};
      line["event"] = "sample";
      batch += line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
      if (batch.size() >= kFlushBytes) {
        bytes += batch.size();
        batch.clear();
      }
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

// What it does now: MonitorStream::feed, std::to_chars into the stream's reused batch.
void BM_SampleLines_ToChars(benchmark::State& state) {
  const auto clients = static_cast<std::size_t>(state.range(0));
  const auto recs = records();
  std::vector<MonitorStream> streams;
  for (std::size_t c = 0; c < clients; ++c) {
    MonitorSpec m;
    m.connection = c + 1;
    m.signals = forty_five_signals();
    streams.emplace_back(std::move(m), 1000.0);
  }
  std::size_t bytes = 0, k = 0;
  for (auto _ : state) {
    const SampleRecord r = at(recs, k++);
    for (MonitorStream& s : streams) {
      std::size_t room = std::size_t{1} << 30;
      s.feed(r, room);
      if (s.batch().size() >= kFlushBytes) {
        bytes += s.batch().size();
        s.batch().clear();
      }
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

// A client whose buffer is full: the samples are counted lost, nothing is formatted.
void BM_SampleLines_StalledClients(benchmark::State& state) {
  const auto clients = static_cast<std::size_t>(state.range(0));
  const auto recs = records();
  std::vector<MonitorStream> streams;
  for (std::size_t c = 0; c < clients; ++c) {
    MonitorSpec m;
    m.connection = c + 1;
    m.signals = forty_five_signals();
    streams.emplace_back(std::move(m), 1000.0);
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const SampleRecord r = at(recs, k++);
    for (MonitorStream& s : streams) {
      std::size_t room = 0;
      s.feed(r, room);
    }
  }
  benchmark::DoNotOptimize(streams.front().totals().lost_client);
}

BENCHMARK(BM_SampleLines_NlohmannJson)->Arg(1)->Arg(10);
BENCHMARK(BM_SampleLines_ToChars)->Arg(1)->Arg(10);
BENCHMARK(BM_SampleLines_StalledClients)->Arg(50);

}  // namespace

BENCHMARK_MAIN();
