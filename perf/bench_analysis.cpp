// The analyses' heavy parts: C(r) of one frame (pairs per second; the O(N^2) pair kernel and its
// binning) and the turning delays of N fish over M frames (one gemm per lag; multiply-adds per
// second), on the default execution space.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/turn_delays.hpp"
#include "shoal/analysis/correlation.hpp"
#include "shoal/core/initial_condition.hpp"

namespace {

void correlation_frame(benchmark::State& state) {
  const int n = int(state.range(0));
  const shoal::HostState s = shoal::disk_initial_state(n, 1);
  std::vector<double> ax, ay;
  for (const double theta : s.theta) {
    ax.push_back(std::cos(theta));
    ay.push_back(std::sin(theta));
  }
  const double range = 2.0 * std::sqrt(n / 3.141592653589793) + 0.5;
  for (auto _ : state) {
    Kokkos::Timer timer;
    benchmark::DoNotOptimize(shoal::analysis::correlation_function(s.x, s.y, ax, ay, 0.5, range));
    state.SetIterationTime(timer.seconds());
  }
  state.counters["pairs_per_s"] = benchmark::Counter(
      0.5 * double(n) * double(n - 1), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(correlation_frame)->Arg(1000)->Arg(10000)->UseManualTime()->Unit(benchmark::kMillisecond);

void turn_delays(benchmark::State& state) {
  using Space = Kokkos::DefaultExecutionSpace;
  using Device = Kokkos::Device<Space, Space::memory_space>;
  const int n = int(state.range(0)), m = int(state.range(1));
  Kokkos::View<double**, Kokkos::LayoutLeft, Device> kappa("kappa", n, m);
  Kokkos::View<double**, Device> tau("tau", n, n);
  auto h = Kokkos::create_mirror_view(kappa);
  std::mt19937_64 gen(1);
  std::normal_distribution<double> noise;
  for (int i = 0; i < n; ++i)
    for (int t = 0; t < m; ++t) h(i, t) = noise(gen);
  Kokkos::deep_copy(kappa, h);
  for (auto _ : state) {
    Kokkos::Timer timer;
    shoal::turn_delays<Space, Space::memory_space>(Space(), kappa, m - 1, tau);
    Kokkos::fence();
    state.SetIterationTime(timer.seconds());
  }
  // Every lag 0..m-1: sum over lags of n^2 (m - lag) multiply-adds.
  state.counters["multiply_adds_per_s"] = benchmark::Counter(
      double(n) * n * 0.5 * double(m) * (m + 1), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(turn_delays)->Args({100, 100})->Args({1000, 500})->UseManualTime()
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
