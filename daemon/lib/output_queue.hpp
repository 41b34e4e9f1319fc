// The bytes queued for one connection: appended at the back by any thread (under the server's
// lock), written from the front by the poll thread.
//
// Held in chunks of one fixed size, allocated as the queue grows and freed as it drains: a
// queue takes what it holds rounded up to a chunk, never the doubling of one growing string,
// and every connection's chunks are the same size, so the heap reuses them instead of
// fragmenting (the daemon's heap is locked and never trimmed: what it touches once, it keeps).
#pragma once

#include <sys/uio.h>

#include <algorithm>
#include <cstddef>
#include <deque>
#include <memory>
#include <string_view>

namespace shake::daemon {

class OutputQueue {
 public:
  static constexpr std::size_t kChunkBytes = std::size_t{16} * 1024;

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }

  void append(std::string_view bytes) {
    while (!bytes.empty()) {
      if (chunks_.empty() || tail_ == kChunkBytes) {
        chunks_.push_back(std::make_unique_for_overwrite<char[]>(kChunkBytes));
        tail_ = 0;
      }
      const std::size_t n = std::min(bytes.size(), kChunkBytes - tail_);
      std::copy_n(bytes.data(), n, chunks_.back().get() + tail_);
      tail_ += n;
      size_ += n;
      bytes.remove_prefix(n);
    }
  }

  /// Up to `max` pieces from the front, for writev/sendmsg; returns how many.
  std::size_t front(iovec* pieces, std::size_t max) const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < chunks_.size() && n < max; ++i, ++n) {
      const std::size_t begin = i == 0 ? head_ : 0;
      const std::size_t end = i + 1 == chunks_.size() ? tail_ : kChunkBytes;
      pieces[n] = {chunks_[i].get() + begin, end - begin};
    }
    return n;
  }

  /// The first `n` bytes were written.
  void consume(std::size_t n) {
    size_ -= n;
    head_ += n;
    while (chunks_.size() > 1 && head_ >= kChunkBytes) {
      head_ -= kChunkBytes;
      chunks_.pop_front();
    }
    if (size_ == 0) head_ = tail_ = 0;  // the last chunk stays for the next lines
  }

  void clear() { consume(size_); }

 private:
  std::deque<std::unique_ptr<char[]>> chunks_;
  std::size_t head_ = 0;  ///< read offset in the first chunk
  std::size_t tail_ = 0;  ///< write offset in the last chunk
  std::size_t size_ = 0;
};

}  // namespace shake::daemon
