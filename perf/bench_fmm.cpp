// The FMM (kernels/fmm.hpp): points per second against the direct sum, on a uniform disc and a
// clustered school, at tolerances 1e-6, 1e-10 and 1e-13; its workspace and the process's peak
// memory; and whole steps with the FMM. flow_fmm/N/... next to flow_kernel/N gives the crossover
// that `--flow auto` uses (fmm_auto_crossover).
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/fmm.hpp"
#include "kernels/update.hpp"
#include "bench_support.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"

namespace {

/// A uniform disc of density 1 (0), or clumps whose widths span four decades (1).
shoal::HostState school(int n, int kind) {
  if (kind == 0) return shoal::disk_initial_state(n, 1);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  shoal::HostState s;
  const int clumps = 1 + n / 1000;
  const double span = 3 * std::sqrt(double(n));
  for (int c = 0; c < clumps; ++c) {
    const double cx = span * unit(gen), cy = span * unit(gen);
    const double width = std::pow(10.0, -2 + 4 * unit(gen));
    for (int i = 0; i < n / clumps; ++i) {
      const double r = width * std::sqrt(unit(gen)), a = 6.283185307179586 * unit(gen);
      s.x.push_back(cx + r * std::cos(a));
      s.y.push_back(cy + r * std::sin(a));
      s.theta.push_back(6.283185307179586 * unit(gen));
    }
  }
  while (int(s.x.size()) < n) {  // the remainder, spread out
    s.x.push_back(span * unit(gen));
    s.y.push_back(span * unit(gen));
    s.theta.push_back(6.283185307179586 * unit(gen));
  }
  return s;
}

double max_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

/// flow_fmm/N/tolerance exponent/school
template <class Space>
void flow_fmm(benchmark::State& state) {
  using Memory = typename Space::memory_space;
  const int n = int(state.range(0));
  const double tol = std::pow(10.0, -double(state.range(1)));
  const shoal::bench::Dipoles<Space> d(school(n, int(state.range(2))));
  const auto &x = d.x, &y = d.y, &c_re = d.c_re, &c_im = d.c_im;
  Space space;
  shoal::FlowField<Memory> flow(n);
  shoal::FmmFlow<Space> fmm(shoal::FmmParameters{tol});
  fmm.compute(space, x, y, c_re, c_im, flow);  // warm-up: the workspace
  space.fence();
  shoal::FmmStatistics sum{};
  int runs = 0;
  for (auto _ : state) {
    Kokkos::Timer timer;
    fmm.compute(space, x, y, c_re, c_im, flow);
    space.fence();
    state.SetIterationTime(timer.seconds());
    const shoal::FmmStatistics& t = fmm.statistics();
    sum.sort += t.sort, sum.tree += t.tree, sum.lists += t.lists, sum.upward += t.upward;
    sum.m2l_seconds += t.m2l_seconds, sum.downward += t.downward, sum.evaluate += t.evaluate;
    ++runs;
  }
  const shoal::FmmStatistics& t = fmm.statistics();
  state.counters["points_per_s"] =
      benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["order"] = t.order;
  state.counters["theta"] = t.theta;
  state.counters["m2l"] = double(t.m2l);
  state.counters["p2p_per_point"] = double(t.p2p_pairs) / n;
  auto ms = [&](double seconds) { return 1e3 * seconds / runs; };
  state.counters["sort_ms"] = ms(sum.sort);
  state.counters["tree_ms"] = ms(sum.tree);
  state.counters["lists_ms"] = ms(sum.lists);
  state.counters["up_ms"] = ms(sum.upward);
  state.counters["m2l_ms"] = ms(sum.m2l_seconds);
  state.counters["down_ms"] = ms(sum.downward);
  state.counters["eval_ms"] = ms(sum.evaluate);
  state.counters["workspace_MB"] = fmm.workspace_bytes() / 1048576.0;
  state.counters["max_rss_MB"] = max_rss_mb();
}

/// flow_fmm_leaf/N/order/leaf size: the FMM on a uniform disc at a given order and leaf size
/// (theta as the tolerances choose it), ms per evaluation and its near (L2P + P2P) and far
/// parts: the measurements behind fmm_leaf_size_for, on each host backend.
template <class Space>
void flow_fmm_leaf(benchmark::State& state) {
  using Memory = typename Space::memory_space;
  const int n = int(state.range(0));
  const shoal::bench::Dipoles<Space> d(school(n, 0));
  Space space;
  shoal::FlowField<Memory> flow(n);
  shoal::FmmParameters parameters;
  parameters.order = int(state.range(1));
  parameters.leaf_size = int(state.range(2));
  shoal::FmmFlow<Space> fmm(parameters);
  fmm.compute(space, d.x, d.y, d.c_re, d.c_im, flow);  // warm-up: the workspace
  space.fence();
  double best = 1e300, near = 0, far = 0;
  for (auto _ : state) {
    Kokkos::Timer timer;
    fmm.compute(space, d.x, d.y, d.c_re, d.c_im, flow);
    space.fence();
    const double seconds = timer.seconds();
    state.SetIterationTime(seconds);
    if (seconds < best) {  // the parts of the fastest evaluation (a busy machine's noise aside)
      best = seconds;
      const shoal::FmmStatistics& t = fmm.statistics();
      near = t.evaluate;
      far = t.upward + t.m2l_seconds + t.downward;
    }
  }
  state.counters["best_ms"] = 1e3 * best;
  state.counters["near_ms"] = 1e3 * near;
  state.counters["far_ms"] = 1e3 * far;
  state.counters["order"] = fmm.order();
  state.counters["leaf"] = fmm.leaf_size();
  state.counters["default_leaf"] = shoal::fmm_leaf_size_for(fmm.order());  // what runs take
}

/// The FMM's near field against the direct sum on the same school, the two in turn in every
/// iteration: one leaf holds every point (leaf_size = N), so the FMM's evaluation is its P2P over
/// all N^2 pairs (and the L2P of an empty local expansion). The fastest iteration of each, in ns
/// per pair, and their ratio near_over_direct: the two add the same terms, both vectorised over
/// the sources, so a ratio well above 1 says that the near field's inner loop lost its
/// vectorisation (bench.smoke fails above 1.5).
template <class Space>
void flow_fmm_near(benchmark::State& state) {
  using Memory = typename Space::memory_space;
  const int n = int(state.range(0));
  const shoal::bench::Dipoles<Space> d(shoal::disk_initial_state(n, 1));
  Space space;
  shoal::FlowField<Memory> near(n), direct(n);
  shoal::FmmParameters parameters{1e-10};
  parameters.leaf_size = n;
  shoal::FmmFlow<Space> fmm(parameters);
  fmm.compute(space, d.x, d.y, d.c_re, d.c_im, near);  // warm-up: the workspace
  space.fence();
  double best_near = 1e300, best_direct = 1e300;
  for (auto _ : state) {
    Kokkos::Timer timer;
    fmm.compute(space, d.x, d.y, d.c_re, d.c_im, near);
    space.fence();
    const double fmm_seconds = timer.seconds();
    best_near = std::min(best_near, fmm.statistics().evaluate);
    timer.reset();
    shoal::direct_flow<Space, Memory>(space, d.x, d.y, d.c_re, d.c_im, direct);
    space.fence();
    const double direct_seconds = timer.seconds();
    best_direct = std::min(best_direct, direct_seconds);
    state.SetIterationTime(fmm_seconds + direct_seconds);
  }
  if (fmm.statistics().leaves != 1) {
    state.SkipWithError("the FMM's tree has more than one leaf: its far field would be timed too");
    return;
  }
  const double pairs = double(n) * double(n);
  state.counters["near_ns_per_pair"] = 1e9 * best_near / pairs;
  state.counters["direct_ns_per_pair"] = 1e9 * best_direct / pairs;
  state.counters["near_over_direct"] = best_near / best_direct;
}

/// A whole step with the FMM (ms per step, its parts, and the process's peak memory), the
/// Delaunay after the flow (overlap 0) or alongside it (1), at tolerance 10^-decade (decade 0:
/// the default, shoal::default_flow_tolerance).
template <class Space>
void whole_step_fmm(benchmark::State& state) {
  const int n = int(state.range(0));
  const auto overlap = state.range(1) ? shoal::Overlap::on : shoal::Overlap::off;
  const double tolerance =
      state.range(2) ? std::pow(10.0, -double(state.range(2))) : shoal::default_flow_tolerance;
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 1,
                               shoal::disk_initial_state(n, 1), {shoal::FlowMethod::fmm, tolerance},
                               shoal::DelaunayMethod::repair, overlap);
  state.counters["tolerance"] = tolerance;
  shoal::bench::time_steps(state, sim);
  state.counters["max_rss_MB"] = max_rss_mb();
}

/// A whole step with the FMM, the Delaunay after the flow, the swimmers in index order
/// (sort_every 0) or re-sorted into Morton order every sort_every steps (Simulation): the
/// spatial order side by side with the index order, in one run.
template <class Space>
void whole_step_order(benchmark::State& state) {
  const int n = int(state.range(0));
  shoal::Simulation<Space> sim(Space(), shoal::ModelParameters{}, 1,
                               shoal::disk_initial_state(n, 1), {shoal::FlowMethod::fmm, 1e-10},
                               shoal::DelaunayMethod::repair, shoal::Overlap::off,
                               state.range(1));
  shoal::bench::time_steps(state, sim);
  state.counters["max_rss_MB"] = max_rss_mb();
}

#define SHOAL_FMM_ARGS(sizes)                                              \
  ->ArgsProduct({sizes, {4, 6, 8, 10, 13}, {0, 1}})->UseManualTime()     \
      ->Unit(benchmark::kMillisecond)
#define SHOAL_FMM_CROSSOVER                                                \
  ->ArgsProduct({{2000, 3000, 5000, 7000}, {10}, {0}})->UseManualTime()  \
      ->Unit(benchmark::kMillisecond)

// The leaf size against the order (fmm_leaf_size_for), on both host backends.
#define SHOAL_FMM_LEAF_ARGS                                                              \
  ->ArgsProduct({{10000, 100000}, {8, 12, 16, 20, 26, 32, 38, 44},                          \
                 {16, 24, 32, 48, 64, 96, 128, 192, 256}})                                 \
      ->UseManualTime()->Unit(benchmark::kMillisecond)
#ifdef KOKKOS_ENABLE_SERIAL
BENCHMARK_TEMPLATE(flow_fmm_leaf, Kokkos::Serial) SHOAL_FMM_LEAF_ARGS;
#endif
#ifdef KOKKOS_ENABLE_OPENMP
BENCHMARK_TEMPLATE(flow_fmm_leaf, Kokkos::OpenMP) SHOAL_FMM_LEAF_ARGS;
// The cost against the tolerance, at the decades that SHOAL_FMM_ARGS leaves out; before the
// runs of 10^6 fish, after which the same sizes read up to 1.5x slower (the heap they leave).
BENCHMARK_TEMPLATE(flow_fmm, Kokkos::OpenMP)
    ->ArgsProduct({{10000, 100000}, {3, 5, 7, 9, 11, 12}, {0}})->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(flow_fmm, Kokkos::OpenMP) SHOAL_FMM_ARGS(benchmark::CreateRange(1000, 1000000, 10));
BENCHMARK_TEMPLATE(flow_fmm, Kokkos::OpenMP) SHOAL_FMM_CROSSOVER;
// The near field against the direct sum, at the size that bench.smoke runs and two more.
// At least 0.2 s each (bench.smoke's --benchmark_min_time does not shorten it): the fastest of
// some 50 iterations at 1000 fish, so that a busy machine rarely moves the ratio.
BENCHMARK_TEMPLATE(flow_fmm_near, Kokkos::OpenMP)->Arg(1000)->Arg(3000)->Arg(10000)
    ->MinTime(0.2)->UseManualTime()->Unit(benchmark::kMillisecond);
// How a step's parts grow with N (docs/performance.md's scaling table), then the overlap at five sizes.
// At least 5 s of steps each (a dozen at 10^6): the first steps after the initial disc cost more
// (its first repairs flip and allocate most), so one or two steps would overstate the cost.
// The third argument: the tolerance's decade, 0 the default; at 5x10^4 and 10^6 the step at
// 1e-4 to 1e-10 too (the cost of each tolerance the physics could have chosen).
BENCHMARK_TEMPLATE(whole_step_fmm, Kokkos::OpenMP)
    ->ArgsProduct({{1000, 3000, 10000, 30000, 50000, 100000, 300000, 1000000}, {0}, {0}})
    ->ArgsProduct({{10000, 30000, 100000, 300000, 1000000}, {1}, {0}})
    ->ArgsProduct({{50000, 1000000}, {0}, {4, 6, 8, 10}})
    ->MinTime(5)->UseManualTime()->Unit(benchmark::kMillisecond);
// The spatial order: off (0) against a re-sort every 1, 10 and 100 steps; at 1,000 fish off and
// every 10 (perf/test_tables.py's order table, and bench.smoke's).
BENCHMARK_TEMPLATE(whole_step_order, Kokkos::OpenMP)
    ->ArgsProduct({{1000}, {0, 10}})
    ->ArgsProduct({{10000, 100000, 1000000}, {0, 1, 10, 100}})
    ->MinTime(5)->UseManualTime()->Unit(benchmark::kMillisecond);
#endif
#ifdef KOKKOS_ENABLE_CUDA
BENCHMARK_TEMPLATE(flow_fmm, Kokkos::Cuda) SHOAL_FMM_ARGS(benchmark::CreateRange(10000, 1000000, 10));
// On a GPU the host is idle while the flow runs: the overlap should pay there.
BENCHMARK_TEMPLATE(whole_step_fmm, Kokkos::Cuda)
    ->ArgsProduct({{10000, 100000, 1000000}, {0, 1}, {0}})
    ->UseManualTime()->Unit(benchmark::kMillisecond);
#endif

}  // namespace
