// HDBSCAN of one frame (min_cluster_size = min_samples = 5): points per second, on the default
// start (uniform in a disc of density 1) and on a school-like layout (dense schools of very
// different sizes and a few stragglers).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "shoal/analysis/hdbscan.hpp"
#include "shoal/core/initial_condition.hpp"

namespace {

struct Frame {
  std::vector<double> x, y;
};

Frame disc(int n) {
  const shoal::HostState s = shoal::disk_initial_state(n, 1);
  return {s.x, s.y};
}

// Schools of density 1 with sizes from a heavy-tailed law, spread over ten times their area, and
// 5 % stragglers over it.
Frame schools(int n) {
  std::mt19937_64 gen(2013);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double pi = 3.141592653589793, side = std::sqrt(10.0 * n);
  Frame f;
  const int in_schools = n - n / 20;
  while (static_cast<int>(f.x.size()) < in_schools) {
    const int size = std::min(in_schools - static_cast<int>(f.x.size()),
                              static_cast<int>(20 / std::pow(unit(gen) + 1e-3, 1.2)));
    const double cx = side * unit(gen), cy = side * unit(gen), radius = std::sqrt(size / pi);
    for (int i = 0; i < size; ++i) {
      const double r = radius * std::sqrt(unit(gen)), phi = 2 * pi * unit(gen);
      f.x.push_back(cx + r * std::cos(phi));
      f.y.push_back(cy + r * std::sin(phi));
    }
  }
  while (static_cast<int>(f.x.size()) < n) {
    f.x.push_back(side * unit(gen));
    f.y.push_back(side * unit(gen));
  }
  return f;
}

template <Frame (*make)(int)>
void hdbscan_frame(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Frame f = make(n);
  int clusters = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const shoal::analysis::Clustering c = shoal::analysis::hdbscan(f.x, f.y, {});
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    clusters = c.count;
  }
  state.counters["clusters"] = clusters;
  state.counters["points_per_s"] =
      benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}

BENCHMARK_TEMPLATE(hdbscan_frame, disc)
    ->Arg(1000)->Arg(10000)->Arg(50000)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(hdbscan_frame, schools)
    ->Arg(1000)->Arg(10000)->Arg(50000)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
