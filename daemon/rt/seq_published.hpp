// One record of several fields, published by the RT thread and read whole by any thread.
//
// A sequence lock over atomic words: the single writer makes the sequence odd, stores the
// record's bytes word by word, and makes it even again; a reader copies the words between two
// reads of an even, unchanged sequence, and retries otherwise. The writer never waits (it is
// the RT thread); a reader retries only while a store is in progress (a few dozen ns). Every
// access is atomic, so ThreadSanitizer has nothing to report, and the record is never seen
// half old and half new (the fields of a latched fault belong together).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace shake::daemon::rt {

template <class T>
class SeqPublished {
  static_assert(std::is_trivially_copyable_v<T>, "published bytewise");
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  /// The single writer. \note real-time safe.
  void store(const T& value) noexcept {
    std::array<std::uint64_t, kWords> w{};
    std::memcpy(w.data(), &value, sizeof(T));
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    // Release on each word, not a fence (ThreadSanitizer does not model fences; GCC refuses
    // them under -fsanitize=thread): a reader that sees a new word also sees the odd sequence.
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }

  /// Any thread: a consistent copy.
  [[nodiscard]] T load() const noexcept {
    std::array<std::uint64_t, kWords> w{};
    for (;;) {
      const std::uint32_t before = seq_.load(std::memory_order_acquire);
      if ((before & 1u) != 0) continue;
      // Acquire on each word keeps the second read of the sequence after them.
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == before) break;
    }
    T value;
    std::memcpy(static_cast<void*>(&value), w.data(), sizeof(T));  // T is trivially copyable
    return value;
  }

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace shake::daemon::rt
