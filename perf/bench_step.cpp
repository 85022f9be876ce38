// A whole step, split into its parts (ms per step), and the cost of writing one frame.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdio>
#include <string>

#include <Kokkos_Core.hpp>

#include "bench_support.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/io/trajectory.hpp"

namespace {

template <class Space>
void whole_step(benchmark::State& state) {
  const int n = int(state.range(0));
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 1,
                               shoal::disk_initial_state(n, 1));
  shoal::bench::time_steps(state, sim);

  // Output: one frame appended (open, extend, write, flush, close), amortised over
  // --save-every 100 steps in a run.
  const std::string path = "/tmp/shoal-bench-" + std::to_string(getpid()) + ".h5";
  shoal::RunInfo info;
  info.N = n;
  const shoal::HostState s = sim.state();
  shoal::create_trajectory(path, info, s, 0.0, true);
  Kokkos::Timer timer;
  const int frames = 5;
  for (int f = 0; f < frames; ++f) shoal::append_frame(path, s, 0.0);
  state.counters["output_ms_per_frame"] = 1e3 * timer.seconds() / frames;
  std::remove(path.c_str());
}

#ifdef KOKKOS_ENABLE_SERIAL
BENCHMARK_TEMPLATE(whole_step, Kokkos::Serial)
    ->Arg(1000)->Arg(10000)->Arg(50000)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif
#ifdef KOKKOS_ENABLE_OPENMP
BENCHMARK_TEMPLATE(whole_step, Kokkos::OpenMP)
    ->Arg(1000)->Arg(10000)->Arg(50000)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif
#ifdef KOKKOS_ENABLE_CUDA
BENCHMARK_TEMPLATE(whole_step, Kokkos::Cuda)
    ->Arg(1000)->Arg(10000)->Arg(50000)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace
