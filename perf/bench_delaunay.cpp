// The Delaunay neighbours of one step: a rebuild against a repair (the last step's triangulation
// with its vertices moved and flipped back to Delaunay), on the same positions, ms per step.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>

#include <Kokkos_Core.hpp>

#include "shoal/delaunay.hpp"
#include "shoal/initial_condition.hpp"

namespace {

using HostView = Kokkos::View<double*, Kokkos::HostSpace>;

// A school's motion without its cost: the default disc (density 1), every fish swimming at unit
// speed along its heading, the heading diffusing as under the paper's noise (I_n = 0.5), dt = 0.01.
struct DiscSchool {
  HostView x, y;
  std::vector<double> theta;
  std::mt19937_64 rng{7};
  std::normal_distribution<double> normal{0.0, 1.0};
  double dt = 0.01, noise = std::sqrt(2 * 0.5 * 0.01);

  explicit DiscSchool(int n)
      : x("shoal::bench::x", n), y("shoal::bench::y", n) {
    const shoal::HostState s = shoal::disk_initial_state(n, 1);
    for (int i = 0; i < n; ++i) {
      x(i) = s.x[i];
      y(i) = s.y[i];
    }
    theta = s.theta;
  }
  void step() {
    for (std::size_t i = 0; i < theta.size(); ++i) {
      x(i) += dt * std::cos(theta[i]);
      y(i) += dt * std::sin(theta[i]);
      theta[i] += noise * normal(rng);
    }
  }
};

void delaunay_repair_vs_rebuild(benchmark::State& state) {
  const int n = int(state.range(0));
  DiscSchool school(n);
  shoal::DelaunayNeighbours repair(shoal::DelaunayMethod::repair);
  shoal::DelaunayNeighbours rebuild(shoal::DelaunayMethod::rebuild);
  shoal::NeighbourGraph<Kokkos::HostSpace> a, b;
  for (int warm = 0; warm < 3; ++warm) {  // the first call of each rebuilds; let them settle
    school.step();
    repair.build(school.x, school.y, a);
    rebuild.build(school.x, school.y, b);
  }
  const shoal::DelaunayCounters before = repair.counters();
  double rebuild_seconds = 0, repair_seconds = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    school.step();
    Kokkos::Timer timer;
    rebuild.build(school.x, school.y, b);
    rebuild_seconds += timer.seconds();
    timer.reset();
    repair.build(school.x, school.y, a);
    const double seconds = timer.seconds();
    repair_seconds += seconds;
    state.SetIterationTime(seconds);
    ++steps;
  }
  const shoal::DelaunayCounters& c = repair.counters();
  const double per = steps > 0 ? 1.0 / double(steps) : 0.0;
  state.counters["rebuild_ms"] = 1e3 * rebuild_seconds * per;
  state.counters["repair_ms"] = 1e3 * repair_seconds * per;
  state.counters["speedup"] = repair_seconds > 0 ? rebuild_seconds / repair_seconds : 0.0;
  state.counters["flips_per_step"] = double(c.flips - before.flips) * per;
  state.counters["moved_per_step"] = double(c.moves - before.moves) * per;
  state.counters["fallbacks"] = double(c.fallbacks - before.fallbacks);
}

BENCHMARK(delaunay_repair_vs_rebuild)
    ->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)
    ->UseManualTime()->Unit(benchmark::kMillisecond);

// The repair alone, step after step with nothing between (no rebuild to evict its caches), and
// its phases: for the repair's own scaling with OMP_NUM_THREADS.
void delaunay_repair_phases(benchmark::State& state) {
  const int n = int(state.range(0));
  DiscSchool school(n);
  shoal::DelaunayNeighbours repair(shoal::DelaunayMethod::repair);
  shoal::NeighbourGraph<Kokkos::HostSpace> graph;
  for (int warm = 0; warm < 3; ++warm) {
    school.step();
    repair.build(school.x, school.y, graph);
  }
  const shoal::DelaunayCounters before = repair.counters();
  std::int64_t steps = 0;
  for (auto _ : state) {
    school.step();
    Kokkos::Timer timer;
    repair.build(school.x, school.y, graph);
    state.SetIterationTime(timer.seconds());
    ++steps;
  }
  const shoal::DelaunayCounters& c = repair.counters();
  const double ms = steps > 0 ? 1e3 / double(steps) : 0.0;
  state.counters["dt_search_ms"] = (c.search_seconds - before.search_seconds) * ms;
  state.counters["dt_flip_ms"] = (c.flip_seconds - before.flip_seconds) * ms;
  state.counters["dt_move_ms"] = (c.move_seconds - before.move_seconds) * ms;
  state.counters["dt_rows_ms"] = (c.rows_seconds - before.rows_seconds) * ms;
  state.counters["flips_per_step"] = double(c.flips - before.flips) * ms / 1e3;
  state.counters["fallbacks"] = double(c.fallbacks - before.fallbacks);
}

BENCHMARK(delaunay_repair_phases)
    ->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
