// One monitor stream fed by hand: its tick grid, the values as recorded, the gap lines that
// stand for what the ring dropped or the client had no room for, monitor_end's totals, and
// formatting without allocation once its batch has grown.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "daemon/core/monitor_stream.hpp"
#include "daemon/protocol/monitor_events.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/rt/spsc_ring.hpp"
#include "support/no_alloc_guard.hpp"

namespace shake::daemon::monitor_stream_test {
namespace {

using K = SignalRef::Kind;
using nlohmann::json;
constexpr std::size_t kPlenty = std::size_t{1} << 30;

SampleRecord record(std::uint64_t tick) {
  SampleRecord r;
  r.tick = tick;
  r.time_s = static_cast<double>(tick) * 1e-3;
  r.displacement_m[0] = 1e-4F * static_cast<float>(tick);
  r.valve[1] = -0.5F;
  r.run_index = static_cast<std::int64_t>(tick);
  return r;
}

MonitorSpec request(std::uint64_t decimation, std::optional<double> duration_s = std::nullopt,
                    std::vector<SignalRef> signals = {{K::Displacement, 0}, {K::Valve, 1}}) {
  MonitorSpec m;
  m.connection = 7;
  m.signals = std::move(signals);
  m.decimation = decimation;
  m.duration_s = duration_s;
  return m;
}

/// The stream's lines so far, parsed (and taken from its batch).
std::vector<json> take_lines(MonitorStream& m) {
  std::vector<json> out;
  std::istringstream in(m.batch());
  std::string line;
  while (std::getline(in, line)) out.push_back(json::parse(line));
  m.batch().clear();
  return out;
}

std::vector<std::uint64_t> sample_ticks(const std::vector<json>& lines) {
  std::vector<std::uint64_t> ticks;
  for (const auto& j : lines) {
    if (j["event"] == "sample") ticks.push_back(j["tick"].get<std::uint64_t>());
  }
  return ticks;
}

TEST(MonitorStream, SamplesEveryDecimationTickFromItsFirstUntilTheDuration) {
  MonitorStream m(request(10, 0.1), 1000.0);
  std::size_t room = kPlenty;
  for (std::uint64_t t = 5; t < 300; ++t) m.feed(record(t), room);
  EXPECT_TRUE(m.rig_done());
  m.finish("duration");
  const auto lines = take_lines(m);
  EXPECT_EQ(sample_ticks(lines),
            (std::vector<std::uint64_t>{5, 15, 25, 35, 45, 55, 65, 75, 85, 95}));
  const json& end = lines.back();
  EXPECT_EQ(end["event"], "monitor_end");
  EXPECT_EQ(end["samples"], 10);
  EXPECT_EQ(end["lost"], 0);
  EXPECT_EQ(end["gaps"], 0);
  EXPECT_EQ(end["reason"], "duration");
}

TEST(MonitorStream, ValuesReadBackAsRecordedFloatsIntegersAndNull) {
  MonitorStream m(request(1, std::nullopt,
                          {{K::Displacement, 0},
                           {K::Pressure, 2},
                           {K::Error, 0},
                           {K::ServoMode, 0},
                           {K::RunIndex, 0},
                           {K::Supply, 0}}),
                  1000.0);
  SampleRecord r = record(3);
  r.displacement_m[0] = 0.1F;
  r.pressure_pa[2] = std::numeric_limits<float>::quiet_NaN();
  r.drive_m[0] = 0.012345679F;
  r.feedback_m[0] = 0.0123F;
  r.servo_mode = 3;
  r.run_index = 123456789012;
  r.supply_pressure_pa = 2.5e7F;
  r.time_s = 12.345;
  std::size_t room = kPlenty;
  m.feed(r, room);
  const std::string text = m.batch();
  const auto lines = take_lines(m);
  ASSERT_EQ(lines.size(), 1u);
  const json& v = lines[0]["values"];
  EXPECT_EQ(v[0].get<float>(), 0.1F) << text;
  EXPECT_NE(text.find("[0.1,"), std::string::npos) << "the float's shortest form: " << text;
  EXPECT_TRUE(v[1].is_null()) << "NaN is not JSON: " << text;
  const double error = static_cast<double>(r.drive_m[0]) - static_cast<double>(r.feedback_m[0]);
  EXPECT_EQ(v[2].get<float>(), static_cast<float>(error)) << "exact, then at float precision";
  EXPECT_TRUE(v[3].is_number_integer());
  EXPECT_EQ(v[3], 3);
  EXPECT_EQ(v[4].get<std::int64_t>(), 123456789012);
  EXPECT_EQ(v[5].get<float>(), 25.0F) << "MPa, as status says it: " << text;
  EXPECT_EQ(lines[0]["tick"], 3);
  EXPECT_EQ(lines[0]["t_s"].get<double>(), 12.345);
}

/// `line` read as protocol type E, written back: the same line, no field more or less.
template <class E>
void expect_reads_back(const json& line) {
  json back = protocol::encode(protocol::decode<E>(line));
  back["event"] = E::kEvent;
  EXPECT_EQ(back, line);
}

TEST(MonitorStream, ItsLinesWrittenByHandAreTheProtocolsEvents) {
  MonitorStream m(request(10, 0.5), 1000.0);
  std::size_t room = kPlenty;
  for (std::uint64_t t = 0; t < 205; ++t) m.feed(record(t), room);
  for (std::uint64_t t = 437; t < 460; ++t) m.feed(record(t), room);  // the ring dropped some
  room = 0;
  for (std::uint64_t t = 460; t < 480; ++t) m.feed(record(t), room);  // the client had no room
  m.finish("shutdown");
  std::set<std::string> kinds;
  for (const json& line : take_lines(m)) {
    const auto kind = protocol::event_name(line);
    ASSERT_TRUE(kind) << line.dump();
    kinds.insert(*kind);
    if (*kind == protocol::SampleEvent::kEvent) expect_reads_back<protocol::SampleEvent>(line);
    if (*kind == protocol::GapEvent::kEvent) expect_reads_back<protocol::GapEvent>(line);
    if (*kind == protocol::MonitorEndEvent::kEvent) {
      expect_reads_back<protocol::MonitorEndEvent>(line);
    }
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"sample", "gap", "monitor_end"}));
}

TEST(MonitorStream, TicksTheRingDroppedBecomeOneGapLineBeforeTheNextSample) {
  MonitorStream m(request(10), 1000.0);
  std::size_t room = kPlenty;
  for (std::uint64_t t = 0; t < 205; ++t) m.feed(record(t), room);
  for (std::uint64_t t = 437; t < 460; ++t) m.feed(record(t), room);  // 205..436 dropped
  const auto lines = take_lines(m);
  // samples 0..200, then grid ticks 210..430 missing (23), then 440 and 450
  ASSERT_EQ(lines.size(), 21u + 1u + 2u);
  const json& gap = lines[21];
  EXPECT_EQ(gap["event"], "gap");
  EXPECT_EQ(gap["from_tick"], 210);
  EXPECT_EQ(gap["samples"], 23);
  EXPECT_EQ(gap["ticks"], 230);
  EXPECT_EQ(gap["ring"], 23);
  EXPECT_EQ(gap["client"], 0);
  EXPECT_EQ(lines[22]["tick"], 440) << "the grid goes on where it was";
  EXPECT_EQ(m.totals().lost_ring, 23u);
  EXPECT_EQ(m.totals().gaps, 1u);
}

TEST(MonitorStream, WhatTheServoThreadsRingDropsIsCountedAsTheRings) {
  // The servo thread's ring (as servo_station.hpp sizes it) while its consumer falls behind:
  // it keeps the oldest 8192 records and drops the newer ones; the stream says how many.
  using Ring = rt::SpscRing<SampleRecord, 8192>;
  auto ring = std::make_unique<Ring>();
  MonitorStream m(request(1), 1000.0);
  std::size_t room = kPlenty;
  const auto drain = [&] {
    rt::Sequenced<SampleRecord> s;
    while (ring->pop(s)) m.feed(s.value, room);
  };
  std::uint64_t tick = 0;
  for (; tick < 10000; ++tick) ring->push(record(tick));  // nothing read meanwhile
  drain();
  for (; tick < 10100; ++tick) ring->push(record(tick));
  drain();
  EXPECT_EQ(ring->overruns(), 10000u - 8192u);
  EXPECT_EQ(m.totals().lost_ring, ring->overruns());
  EXPECT_EQ(m.totals().samples, 8192u + 100u);
  std::vector<json> gaps;
  for (const auto& j : take_lines(m)) {
    if (j["event"] == "gap") gaps.push_back(j);
  }
  ASSERT_EQ(gaps.size(), 1u);
  EXPECT_EQ(gaps[0]["from_tick"], 8192);
  EXPECT_EQ(gaps[0]["ring"], 1808);
}

TEST(MonitorStream, ADropThatReachesTheEndIsCountedUpToTheEndOnly) {
  MonitorStream m(request(10, 0.1), 1000.0);  // grid 0..90
  std::size_t room = kPlenty;
  for (std::uint64_t t = 0; t < 45; ++t) m.feed(record(t), room);
  m.feed(record(1000), room);  // 45..999 dropped
  EXPECT_TRUE(m.rig_done());
  m.finish("duration");
  const auto lines = take_lines(m);
  EXPECT_EQ(sample_ticks(lines), (std::vector<std::uint64_t>{0, 10, 20, 30, 40}));
  const json& gap = lines[lines.size() - 2];
  EXPECT_EQ(gap["from_tick"], 50);
  EXPECT_EQ(gap["samples"], 5) << "50, 60, 70, 80, 90: the ticks after the end were never owed";
  EXPECT_EQ(lines.back()["lost_ring"], 5);
  EXPECT_EQ(lines.back()["samples"], 5);
}

TEST(MonitorStream, SamplesWithoutRoomAreTheClients) {
  MonitorStream m(request(1), 1000.0);
  std::size_t room = kPlenty, none = 0;
  m.feed(record(0), room);
  for (std::uint64_t t = 1; t <= 7; ++t) m.feed(record(t), none);
  m.feed(record(8), room);
  const auto lines = take_lines(m);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1]["event"], "gap");
  EXPECT_EQ(lines[1]["from_tick"], 1);
  EXPECT_EQ(lines[1]["samples"], 7);
  EXPECT_EQ(lines[1]["client"], 7);
  EXPECT_EQ(lines[1]["ring"], 0);
  EXPECT_EQ(lines[2]["tick"], 8);
  EXPECT_EQ(m.totals().lost_client, 7u);
}

TEST(MonitorStream, WritesWithinItsRoomAndTakesWhatItWroteOffIt) {
  MonitorStream m(request(1), 1000.0);
  const std::size_t given = 1000;
  std::size_t room = given;
  for (std::uint64_t t = 0; t < 50; ++t) m.feed(record(t), room);
  EXPECT_LE(m.batch().size(), given) << "the room is never overrun";
  EXPECT_EQ(room, given - m.batch().size());
  EXPECT_GT(m.totals().samples, 0u);
  EXPECT_EQ(m.totals().samples + m.totals().lost_client, 50u);
}

TEST(MonitorStream, OneGapCanHoldBothCauses) {
  MonitorStream m(request(1), 1000.0);
  std::size_t room = kPlenty;
  m.feed(record(0), room);
  std::size_t none = 0;
  m.feed(record(1), none);  // no room: the client's
  m.feed(record(2), none);  // the client's
  m.feed(record(6), room);  // 3, 4, 5 dropped by the ring; 6 written
  const auto lines = take_lines(m);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1]["from_tick"], 1);
  EXPECT_EQ(lines[1]["samples"], 5);
  EXPECT_EQ(lines[1]["client"], 2);
  EXPECT_EQ(lines[1]["ring"], 3);
  EXPECT_EQ(lines[2]["tick"], 6);
}

TEST(MonitorStream, AtShutdownThePendingGapComesBeforeMonitorEnd) {
  MonitorStream m(request(2), 1000.0);
  std::size_t room = kPlenty, none = 0;
  for (std::uint64_t t = 0; t < 10; ++t) m.feed(record(t), t < 4 ? room : none);
  m.finish("shutdown");
  const auto lines = take_lines(m);
  ASSERT_EQ(lines.size(), 2u + 1u + 1u);
  EXPECT_EQ(lines[2]["event"], "gap");
  EXPECT_EQ(lines[2]["from_tick"], 4);
  EXPECT_EQ(lines[2]["samples"], 3);
  const json& end = lines[3];
  EXPECT_EQ(end["event"], "monitor_end");
  EXPECT_EQ(end["reason"], "shutdown");
  EXPECT_EQ(end["samples"], 2);
  EXPECT_EQ(end["lost"], 3);
  EXPECT_EQ(end["lost_client"], 3);
  EXPECT_EQ(end["gaps"], 1);
}

// Property: whatever the ring drops and whatever room the client has, every grid tick of the
// duration is either a sample line or counted in exactly one gap line, in order.
TEST(MonitorStream, EveryGridTickIsSentOrCountedWhateverIsLost) {
  const std::uint64_t seed = 20240611;
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < 20; ++trial) {
    const std::uint64_t dec = 1 + rng() % 25;
    const double duration = 0.5 + static_cast<double>(rng() % 5000) * 1e-3;
    MonitorStream m(request(dec, duration), 1000.0);
    const std::uint64_t first = rng() % 1000;
    const auto end = first + static_cast<std::uint64_t>(std::llround(duration * 1000.0));
    std::uint64_t tick = first;
    while (!m.rig_done()) {
      std::size_t room = rng() % 4 == 0 ? rng() % 400 : kPlenty;
      for (int i = 0; i < 50; ++i) m.feed(record(tick++), room);
      if (rng() % 3 == 0) tick += rng() % 200;  // the ring dropped these
    }
    m.finish("duration");
    const auto lines = take_lines(m);
    std::uint64_t expect = first, samples = 0, lost = 0;
    for (const auto& j : lines) {
      if (j["event"] == "sample") {
        ASSERT_EQ(j["tick"], expect) << "seed " << seed << " trial " << trial;
        expect += dec;
        ++samples;
      } else if (j["event"] == "gap") {
        ASSERT_EQ(j["from_tick"], expect) << "seed " << seed << " trial " << trial;
        const auto k = j["samples"].get<std::uint64_t>();
        ASSERT_EQ(j["ring"].get<std::uint64_t>() + j["client"].get<std::uint64_t>(), k);
        expect += k * dec;
        lost += k;
      }
    }
    EXPECT_EQ(samples + lost, (end - first + dec - 1) / dec)
        << "seed " << seed << " trial " << trial;
    EXPECT_EQ(lines.back()["samples"], samples);
    EXPECT_EQ(lines.back()["lost"], lost);
  }
}

TEST(MonitorStream, FormatsWithoutAllocatingOnceItsBatchHasGrown) {
  std::vector<SignalRef> signals;
  for (std::size_t i = 0; i < 16; ++i) signals.push_back({K::Displacement, i});
  for (std::size_t i = 0; i < 16; ++i) signals.push_back({K::Valve, i});
  for (std::size_t c = 0; c < 6; ++c) signals.push_back({K::Drive, c});
  for (std::size_t c = 0; c < 6; ++c) signals.push_back({K::Response, c});
  signals.push_back({K::Supply, 0});
  MonitorStream m(request(1, std::nullopt, signals), 1000.0);
  std::size_t room = kPlenty;
  for (std::uint64_t t = 0; t < 200; ++t) m.feed(record(t), room);  // the batch grows once
  m.batch().clear();
  {
    test::NoAllocGuard guard("100 sample lines of 45 signals");
    for (std::uint64_t t = 200; t < 300; ++t) m.feed(record(t), room);
  }
  EXPECT_EQ(m.totals().samples, 300u);
}

}  // namespace
}  // namespace shake::daemon::monitor_stream_test
