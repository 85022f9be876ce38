// How the Delaunay's threads share a call's work: how many threads a school gets, the contiguous
// share of a range that each thread takes, and the chunks of a loop dealt out in such shares, with
// a thread that is done taking chunks from the others' (ChunkShares).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>

namespace shoal::delaunay_detail {

// Below this many swimmers a call runs on one thread (a parallel region costs more).
inline constexpr int parallel_from = 4096;

// The threads for a school of n swimmers, of at most max_threads.
inline int threads_for(int n, int max_threads) { return n >= parallel_from ? max_threads : 1; }

// Where thread t's share of [0, count) begins, of `threads` contiguous shares (the last ends at
// share_begin(count, threads, threads) = count).
inline std::int64_t share_begin(std::int64_t count, int t, int threads) {
  return count * t / threads;
}

// A loop's chunks dealt out in contiguous shares, one a thread. Each thread takes the chunks of its
// own share from the front; one whose share is done takes them from the back of the share with
// the most left. So each thread walks a part of memory of its own, as under a static schedule,
// and the threads still end together where the chunks' costs or the cores' speeds differ.
class ChunkShares {
 public:
  void deal(std::int64_t chunks, int threads) {
    if (room_ < threads) {
      shares_ = std::make_unique<Share[]>(threads);
      room_ = threads;
    }
    dealt_ = threads;
    for (int t = 0; t < threads; ++t)
      shares_[t].range.store(
          pack(share_begin(chunks, t, threads), share_begin(chunks, t + 1, threads)),
          std::memory_order_relaxed);
  }
  // Thread t's next chunk, or -1 when every chunk is taken. Each chunk is taken once: a share's
  // front and back change together, in one atomic word.
  std::int64_t next(int t) {
    if (const std::int64_t c = take(shares_[t], true); c >= 0) return c;
    for (;;) {
      int most = -1;
      std::int64_t most_left = 0;
      for (int u = 0; u < dealt_; ++u) {
        const std::uint64_t r = shares_[u].range.load(std::memory_order_relaxed);
        const std::int64_t left = std::int64_t(r & 0xffffffffu) - std::int64_t(r >> 32);
        if (left > most_left) most = u, most_left = left;
      }
      if (most < 0) return -1;
      if (const std::int64_t c = take(shares_[most], false); c >= 0) return c;
    }
  }

 private:
  // [front, back) of the chunks left in a share, on a cache line of its own.
  struct alignas(64) Share {
    std::atomic<std::uint64_t> range{0};
  };
  static std::uint64_t pack(std::int64_t front, std::int64_t back) {
    return std::uint64_t(front) << 32 | std::uint64_t(back);
  }
  static std::int64_t take(Share& share, bool from_front) {
    std::uint64_t r = share.range.load(std::memory_order_relaxed);
    for (;;) {
      const std::int64_t front = std::int64_t(r >> 32), back = std::int64_t(r & 0xffffffffu);
      if (front >= back) return -1;
      const std::uint64_t rest = from_front ? pack(front + 1, back) : pack(front, back - 1);
      if (share.range.compare_exchange_weak(r, rest, std::memory_order_relaxed))
        return from_front ? front : back - 1;
    }
  }
  std::unique_ptr<Share[]> shares_;
  int room_ = 0, dealt_ = 0;  // shares allocated, and dealt by the last deal
};

}  // namespace shoal::delaunay_detail
