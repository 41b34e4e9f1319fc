// Lock-free single-producer single-consumer ring of fixed capacity (LinuxCNC hal_stream shape).
//
// The producer (the RT thread) never blocks and never waits: when the ring is full the *new*
// record is dropped and the overrun counter goes up, so what the consumer already holds stays
// intact and in order. Every push attempt takes the next sequence number, dropped or not, so the
// consumer sees a drop as a gap in the sequence: gaps summed == overruns().
//
// Indices are free-running 64-bit counters (never wrap in practice); slot = index & (N - 1).
// head_ is written only by the producer, tail_ only by the consumer; release on the writer's
// store and acquire on the other side's load hand the slot contents across threads.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace shake::daemon::rt {

/// A record as it travels through the ring: its sequence number and the payload.
template <class T>
struct Sequenced {
  std::uint64_t seq = 0;
  T value{};
};

template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "records are copied bytewise across threads");

 public:
  static constexpr std::size_t capacity() { return N; }

  /// Producer side. Returns false (and counts an overrun) when full. \note real-time safe.
  bool push(const T& value) noexcept {
    const std::uint64_t seq = next_seq_++;
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & kMask] = Sequenced<T>{seq, value};
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. Returns false when empty. \note real-time safe.
  bool pop(Sequenced<T>& out) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & kMask];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Records waiting; exact from either side's own thread, a hint from any other.
  [[nodiscard]] std::size_t size() const noexcept {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }
  /// Records dropped because the ring was full. Readable from any thread.
  [[nodiscard]] std::uint64_t overruns() const noexcept {
    return overruns_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::uint64_t kMask = N - 1;
  static constexpr std::size_t kCacheLine = 64;

  // Producer-owned and consumer-owned counters on separate cache lines (no false sharing).
  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};
  std::uint64_t next_seq_ = 0;  // producer only
  std::atomic<std::uint64_t> overruns_{0};
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};
  alignas(kCacheLine) std::array<Sequenced<T>, N> slots_{};
};

}  // namespace shake::daemon::rt
