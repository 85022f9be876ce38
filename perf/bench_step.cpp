// A whole step, split into its parts (ms per step), and the cost of writing one frame.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cstdio>
#include <string>

#include <Kokkos_Core.hpp>

#include "shoal/initial_condition.hpp"
#include "shoal/simulation.hpp"
#include "shoal/trajectory.hpp"

namespace {

template <class Space>
void whole_step(benchmark::State& state) {
  const int n = int(state.range(0));
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 1,
                               shoal::disk_initial_state(n, 1));
  sim.step();  // warm-up: first allocations of the triangulation and the graph
  const shoal::StepTimings before = sim.timings();
  for (auto _ : state) {
    Kokkos::Timer timer;
    sim.step();
    state.SetIterationTime(timer.seconds());
  }
  const shoal::StepTimings& t = sim.timings();
  const double steps = double(t.steps - before.steps);
  auto ms = [&](double after, double start) { return 1e3 * (after - start) / steps; };
  state.counters["delaunay_ms"] = ms(t.delaunay, before.delaunay);
  state.counters["copies_ms"] = ms(t.positions_to_host + t.graph_to_device,
                                   before.positions_to_host + before.graph_to_device);
  state.counters["vision_ms"] = ms(t.vision, before.vision);
  state.counters["flow_ms"] = ms(t.flow, before.flow);
  state.counters["update_ms"] = ms(t.update, before.update);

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
