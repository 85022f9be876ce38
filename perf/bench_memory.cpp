// What the machine's memory gives one thread and two: the ceiling of the host parts of a step that
// wait on memory (the Delaunay's search at 10^6 walks about 200 MB of triangulation, one
// dependent load after another). perf/thread-scaling.sh 'memory_' prints the speed-ups.
//
//   memory_triad/MB      a[i] = b[i] + 3 c[i] over three arrays of MB each: streaming bandwidth
//                        (GB_per_s counts the bytes read and written).
//   memory_chase/MB/K    each thread follows K chains of dependent loads through one random
//                        cycle over MB of indices (Sattolo's shuffle), a step of each in turn:
//                        with K = 1 one miss at a time (latency-bound, the search before its
//                        prefetch), with K = 8 eight at once (as the prefetching search overlaps
//                        its misses: bound by what the memory system serves). loads_per_us counts
//                        all threads' loads; each thread's work is fixed, so read the counter, not
//                        the time. At 1 MB the chains stay in cache: the control, which two cores
//                        should run twice as fast.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdint>
#include <random>
#include <vector>

namespace {

void memory_triad(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0)) * (1 << 20) / sizeof(double);
  std::vector<double> a(n), b(n, 1.0), c(n, 2.0);
#pragma omp parallel for schedule(static)  // first touch by the thread that streams it
  for (std::size_t i = 0; i < n; ++i) a[i] = b[i] = c[i] = double(i & 7);
  for (auto _ : state) {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.counters["GB_per_s"] = benchmark::Counter(double(state.iterations()) * 3.0 * double(n) *
                                                  sizeof(double) / 1e9, benchmark::Counter::kIsRate);
  state.counters["threads"] = omp_get_max_threads();
}

void memory_chase(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0)) * (1 << 20) / sizeof(std::uint32_t);
  std::vector<std::uint32_t> next(n);
  for (std::size_t i = 0; i < n; ++i) next[i] = std::uint32_t(i);
  std::mt19937_64 random(7);
  for (std::size_t i = n - 1; i > 0; --i)  // Sattolo: one cycle through every index
    std::swap(next[i], next[std::uniform_int_distribution<std::size_t>(0, i - 1)(random)]);
  const int threads = omp_get_max_threads();
  constexpr int max_chains = 8;
  const int chains = int(state.range(1));
  constexpr std::int64_t steps = 1 << 22;  // of each thread, over its chains, per iteration
  std::vector<std::uint32_t> ends(std::size_t(threads) * 16);
  for (auto _ : state) {
#pragma omp parallel num_threads(threads)
    {
      const int t = omp_get_thread_num();
      std::uint32_t at[max_chains];
      for (int c = 0; c < chains; ++c)  // starts spread over the cycle's indices
        at[c] = std::uint32_t((std::size_t(t) * std::size_t(chains) + std::size_t(c)) * n /
                              (std::size_t(threads) * std::size_t(chains)));
      for (std::int64_t k = 0; k < steps / chains; ++k)
        for (int c = 0; c < chains; ++c) at[c] = next[at[c]];
      std::uint32_t sum = 0;
      for (int c = 0; c < chains; ++c) sum += at[c];
      ends[std::size_t(t) * 16] = sum;  // a cache line apart
    }
    benchmark::DoNotOptimize(ends.data());
  }
  state.counters["loads_per_us"] = benchmark::Counter(
      double(state.iterations()) * double(steps / chains * chains) * threads / 1e6,
      benchmark::Counter::kIsRate);
  state.counters["threads"] = threads;
}

BENCHMARK(memory_triad)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(memory_chase)
    ->Args({1, 1})->Args({256, 1})->Args({256, 8})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
