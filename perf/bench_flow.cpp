// The direct-sum flow kernel: nanoseconds per source-target pair.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/update.hpp"
#include "shoal/initial_condition.hpp"

namespace {

template <class Space>
void flow_kernel(benchmark::State& state) {
  using Memory = typename Space::memory_space;
  using View = Kokkos::View<double*, Memory>;
  const int n = int(state.range(0));
  const shoal::HostState school = shoal::disk_initial_state(n, 1);
  View x("x", n), y("y", n), theta("theta", n), c("c", n), s("s", n), c_re("c_re", n),
      c_im("c_im", n);
  auto copy = [](View v, const std::vector<double>& values) {
    auto h = Kokkos::create_mirror_view(v);
    for (std::size_t i = 0; i < values.size(); ++i) h(i) = values[i];
    Kokkos::deep_copy(v, h);
  };
  copy(x, school.x);
  copy(y, school.y);
  copy(theta, school.theta);
  Space space;
  shoal::headings<Space, Memory>(space, theta, c, s);
  shoal::dipole_strengths<Space, Memory>(space, 0.01, c, s, c_re, c_im);
  shoal::FlowField<Memory> flow(n);
  space.fence();
  for (auto _ : state) {
    Kokkos::Timer timer;
    shoal::direct_flow<Space, Memory>(space, x, y, c_re, c_im, flow);
    space.fence();
    state.SetIterationTime(timer.seconds());
  }
  const double pairs = double(n) * double(n);
  state.counters["ns_per_pair"] = benchmark::Counter(
      pairs * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["pairs_per_s"] =
      benchmark::Counter(pairs, benchmark::Counter::kIsIterationInvariantRate);
}

#ifdef KOKKOS_ENABLE_SERIAL
BENCHMARK_TEMPLATE(flow_kernel, Kokkos::Serial)
    ->Arg(1000)->Arg(5000)->Arg(10000)->Arg(20000)->Arg(50000)
    ->UseManualTime()->Unit(benchmark::kMillisecond);
#endif
#ifdef KOKKOS_ENABLE_OPENMP
BENCHMARK_TEMPLATE(flow_kernel, Kokkos::OpenMP)
    ->Arg(1000)->Arg(5000)->Arg(10000)->Arg(20000)->Arg(50000)
    ->UseManualTime()->Unit(benchmark::kMillisecond);
#endif
#ifdef KOKKOS_ENABLE_CUDA
BENCHMARK_TEMPLATE(flow_kernel, Kokkos::Cuda)
    ->Arg(1000)->Arg(5000)->Arg(10000)->Arg(20000)->Arg(50000)
    ->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace
