// How the Delaunay's threads share their work (src/neighbours/thread_shares.hpp): the contiguous
// shares cover a range once, and ChunkShares hands out every chunk exactly once, its own share
// first and then the others' from the back, on any number of threads.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

#include "neighbours/thread_shares.hpp"

namespace {

using shoal::delaunay_detail::ChunkShares;
using shoal::delaunay_detail::share_begin;

TEST(DelaunayShares, ContiguousSharesCoverTheRangeOnce) {
  for (const std::int64_t count : {0, 1, 5, 4096, 100003})
    for (const int threads : {1, 2, 3, 7, 16}) {
      EXPECT_EQ(share_begin(count, 0, threads), 0);
      EXPECT_EQ(share_begin(count, threads, threads), count);
      for (int t = 0; t < threads; ++t) {
        const std::int64_t size =
            share_begin(count, t + 1, threads) - share_begin(count, t, threads);
        EXPECT_GE(size, count / threads) << count << " over " << threads;
        EXPECT_LE(size, count / threads + 1) << count << " over " << threads;
      }
    }
}

TEST(DelaunayShares, OneThreadTakesItsShareThenTheOthersFromTheBack) {
  ChunkShares shares;
  shares.deal(10, 2);  // shares [0, 5) and [5, 10)
  std::vector<std::int64_t> taken;
  for (std::int64_t c; (c = shares.next(0)) >= 0;) taken.push_back(c);
  EXPECT_EQ(taken, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 9, 8, 7, 6, 5}));
  EXPECT_EQ(shares.next(1), -1);
  shares.deal(3, 1);  // dealt again, fewer threads: the old shares are forgotten
  taken.clear();
  for (std::int64_t c; (c = shares.next(0)) >= 0;) taken.push_back(c);
  EXPECT_EQ(taken, (std::vector<std::int64_t>{0, 1, 2}));
}

TEST(DelaunayShares, EveryChunkIsTakenOnceOnManyThreads) {
  ChunkShares shares;
  for (const std::int64_t chunks : {0, 1, 3, 64, 10007})
    // Up to 4, as the repair's own test: a team of 8 on a machine of 2 cores leaves descriptors in
    // LLVM 14's libomp that LeakSanitizer reports at exit (the sanitize preset's host test).
    for (const int threads : {1, 2, 4}) {
      std::vector<int> times(std::size_t(chunks), 0);
      shares.deal(chunks, threads);
#pragma omp parallel num_threads(threads)
      {
        const int t = omp_get_thread_num();
        for (std::int64_t c; (c = shares.next(t)) >= 0;) {
#pragma omp atomic
          ++times[std::size_t(c)];
        }
      }
      int wrong = 0;
      for (const int n : times) wrong += n != 1;
      EXPECT_EQ(wrong, 0) << chunks << " chunks on " << threads << " threads";
    }
}

}  // namespace
