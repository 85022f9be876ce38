// The direct-sum flow kernels: nanoseconds per source-target pair, and pairs per second.
// flow_kernel is what a step runs on that backend; flow_flat and flow_tiled are the two kernels
// by name, so that each can be measured on every backend.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "bench_support.hpp"
#include "shoal/core/initial_condition.hpp"

namespace {

enum class Kernel { chosen, flat, tiled };

template <class Space, Kernel kernel>
void measure_flow(benchmark::State& state) {
  using Memory = typename Space::memory_space;
  const int n = int(state.range(0));
  const shoal::bench::Dipoles<Space> d(shoal::disk_initial_state(n, 1));
  const auto &x = d.x, &y = d.y, &c_re = d.c_re, &c_im = d.c_im;
  Space space;
  shoal::FlowField<Memory> flow(n);
  for (auto _ : state) {
    Kokkos::Timer timer;
    if constexpr (kernel == Kernel::chosen) {
      shoal::direct_flow<Space, Memory>(space, x, y, c_re, c_im, flow);
    } else if constexpr (kernel == Kernel::flat) {
      shoal::direct_flow_flat<Space, Memory>(space, x, y, c_re, c_im, flow);
    } else {
      shoal::direct_flow_tiled<Space, Memory>(space, x, y, c_re, c_im, flow);
    }
    space.fence();
    state.SetIterationTime(timer.seconds());
  }
  const double pairs = double(n) * double(n);
  state.counters["ns_per_pair"] = benchmark::Counter(
      pairs * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["pairs_per_s"] =
      benchmark::Counter(pairs, benchmark::Counter::kIsIterationInvariantRate);
}

template <class Space>
void flow_kernel(benchmark::State& state) { measure_flow<Space, Kernel::chosen>(state); }
template <class Space>
void flow_flat(benchmark::State& state) { measure_flow<Space, Kernel::flat>(state); }
template <class Space>
void flow_tiled(benchmark::State& state) { measure_flow<Space, Kernel::tiled>(state); }

#define SHOAL_CPU_SIZES ->Arg(1000)->Arg(5000)->Arg(10000)->Arg(20000)->Arg(50000)
#define SHOAL_GPU_SIZES ->Arg(10000)->Arg(50000)->Arg(200000)
#define SHOAL_FLOW_BENCHMARK(kernel, space, sizes) \
  BENCHMARK_TEMPLATE(kernel, space) sizes->UseManualTime()->Unit(benchmark::kMillisecond)

#ifdef KOKKOS_ENABLE_SERIAL
SHOAL_FLOW_BENCHMARK(flow_kernel, Kokkos::Serial, SHOAL_CPU_SIZES);
#endif
#ifdef KOKKOS_ENABLE_OPENMP
SHOAL_FLOW_BENCHMARK(flow_kernel, Kokkos::OpenMP, SHOAL_CPU_SIZES);
SHOAL_FLOW_BENCHMARK(flow_tiled, Kokkos::OpenMP, SHOAL_CPU_SIZES);
#endif
#ifdef KOKKOS_ENABLE_CUDA
SHOAL_FLOW_BENCHMARK(flow_kernel, Kokkos::Cuda, SHOAL_GPU_SIZES);
SHOAL_FLOW_BENCHMARK(flow_flat, Kokkos::Cuda, SHOAL_GPU_SIZES);
#endif

}  // namespace
