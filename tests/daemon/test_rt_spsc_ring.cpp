// SPSC ring: order, sequence numbers, overruns, and that the producer never waits.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "daemon/rt/spsc_ring.hpp"

namespace rt_spsc_ring_test {
namespace {

using shake::daemon::rt::Sequenced;
using shake::daemon::rt::SpscRing;

struct Sample {
  std::uint64_t tick;
  double value;
};

TEST(SpscRing, FifoOrderAcrossWrapAround) {
  SpscRing<Sample, 8> ring;
  Sequenced<Sample> out;
  EXPECT_FALSE(ring.pop(out));
  std::uint64_t expect = 0;
  for (std::uint64_t i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.push(Sample{i, 0.5 * static_cast<double>(i)}));
    if (i % 3 == 2) {  // drain in bursts so head and tail wrap many times
      while (ring.pop(out)) {
        EXPECT_EQ(out.seq, expect);
        EXPECT_EQ(out.value.tick, expect);
        ++expect;
      }
    }
  }
  while (ring.pop(out)) ++expect;
  EXPECT_EQ(expect, 100U);
  EXPECT_EQ(ring.overruns(), 0U);
}

TEST(SpscRing, FullRingDropsTheNewRecordAndCountsIt) {
  SpscRing<Sample, 4> ring;
  for (std::uint64_t i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(Sample{i, 0.0}));
  EXPECT_FALSE(ring.push(Sample{4, 0.0}));
  EXPECT_FALSE(ring.push(Sample{5, 0.0}));
  EXPECT_EQ(ring.overruns(), 2U);
  EXPECT_EQ(ring.size(), 4U);
  Sequenced<Sample> out;
  for (std::uint64_t i = 0; i < 4; ++i) {  // the old records are intact
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out.value.tick, i);
  }
  ASSERT_TRUE(ring.push(Sample{6, 0.0}));
  ASSERT_TRUE(ring.pop(out));
  EXPECT_EQ(out.seq, 6U) << "dropped pushes still consume sequence numbers: the gap shows them";
}

TEST(SpscRing, TwoThreadsSeeContiguousSequencesWhenTheConsumerKeepsUp) {
  constexpr std::uint64_t kRecords = 200'000;
  auto ring = std::make_unique<SpscRing<Sample, 1024>>();
  std::atomic<bool> go{false};
  std::thread producer([&] {
    while (!go.load()) {
    }
    for (std::uint64_t i = 0; i < kRecords; ++i) {
      // A full ring would drop; wait for space only in this test, to get every record through.
      while (ring->size() >= ring->capacity()) std::this_thread::yield();
      ASSERT_TRUE(ring->push(Sample{i, static_cast<double>(i)}));
    }
  });
  go.store(true);
  Sequenced<Sample> out;
  std::uint64_t expect = 0;
  while (expect < kRecords) {
    if (!ring->pop(out)) continue;
    ASSERT_EQ(out.seq, expect);
    ASSERT_EQ(out.value.tick, expect);
    ASSERT_EQ(out.value.value, static_cast<double>(expect));
    ++expect;
  }
  producer.join();
  EXPECT_EQ(ring->overruns(), 0U);
}

TEST(SpscRing, LaggingConsumerCostsCountedRecordsAndTheProducerNeverWaits) {
  constexpr std::uint64_t kRecords = 100'000;
  auto ring = std::make_unique<SpscRing<Sample, 64>>();
  std::atomic<bool> done{false};
  std::uint64_t accepted = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kRecords; ++i) {
      if (ring->push(Sample{i, 0.0})) ++accepted;
    }
    done.store(true);
  });
  // A slow consumer: sleeps between pops, so the ring runs full and the producer drops.
  std::vector<std::uint64_t> seqs;
  Sequenced<Sample> out;
  while (!done.load() || ring->size() > 0) {
    if (ring->pop(out)) {
      seqs.push_back(out.seq);
      ASSERT_EQ(out.seq, out.value.tick);
      if (seqs.size() % 16 == 0) std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  producer.join();
  EXPECT_EQ(seqs.size(), accepted);
  EXPECT_EQ(accepted + ring->overruns(), kRecords);
  EXPECT_GT(ring->overruns(), 0U);
  std::uint64_t gaps = seqs.front();
  for (std::size_t i = 1; i < seqs.size(); ++i) {
    ASSERT_GT(seqs[i], seqs[i - 1]) << "order kept";
    gaps += seqs[i] - seqs[i - 1] - 1;
  }
  gaps += kRecords - 1 - seqs.back();
  EXPECT_EQ(gaps, ring->overruns()) << "every lost record shows as a sequence gap";
}

}  // namespace
}  // namespace rt_spsc_ring_test
