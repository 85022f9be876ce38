// The Delaunay neighbours of one step: a rebuild against a repair (the last step's triangulation
// with its vertices moved and flipped back to Delaunay), on the same positions, ms per step.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include <Kokkos_Core.hpp>

#include "kernels/spatial_order.hpp"
#include "shoal/neighbours/delaunay.hpp"
#include "shoal/core/initial_condition.hpp"

namespace {

using HostView = Kokkos::View<double*, Kokkos::HostSpace>;
using HostConstView = Kokkos::View<const double*, Kokkos::HostSpace>;

// A school's motion without its cost: the default disc (density 1), every fish swimming at unit
// speed along its heading, the heading diffusing as under the paper's noise (I_n = 0.5), dt = 0.01.
// The swimmers are numbered as drawn (at random over the disc), or in the Morton order that a
// run keeps them in (Simulation re-sorts them every few steps).
struct DiscSchool {
  HostView x, y;
  std::vector<double> theta;
  std::mt19937_64 rng{7};
  std::normal_distribution<double> normal{0.0, 1.0};
  double dt = 0.01, noise = std::sqrt(2 * 0.5 * 0.01);

  explicit DiscSchool(int n, bool morton = false)
      : x("shoal::bench::x", n), y("shoal::bench::y", n) {
    const shoal::HostState s = shoal::disk_initial_state(n, 1);
    Kokkos::View<int*, Kokkos::HostSpace> from("shoal::bench::from", n);
    for (int i = 0; i < n; ++i) {
      x(i) = s.x[i];
      y(i) = s.y[i];
      from(i) = i;
    }
    if (morton) shoal::morton_order(Kokkos::DefaultHostExecutionSpace(), HostConstView(x),
                                    HostConstView(y), from);
    theta.resize(n);
    for (int i = 0; i < n; ++i) {
      x(i) = s.x[from(i)];
      y(i) = s.y[from(i)];
      theta[i] = s.theta[from(i)];
    }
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
// its phases: for the repair's own scaling with OMP_NUM_THREADS. `_morton`: the swimmers in
// Morton order, as in a run.
void repair_phases(benchmark::State& state, bool morton) {
  const int n = int(state.range(0));
  DiscSchool school(n, morton);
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

// The repair as a run ages: two repairs side by side on the same positions, one that never
// rebuilds and one that rebuilds after every `rebuild_every` repairs, each step's calls in turn
// (so that a slow spell of the machine falls on both). The swimmers drift among each other while a
// repair leaves the triangulation where its last rebuild put it in memory. Prints the mean ms per
// step of each, every 500 steps, and reports those of the last 1,000 (or all, if fewer).
void delaunay_repair_aged(benchmark::State& state) {
  const int n = int(state.range(0));
  const int steps = int(state.range(1));
  DiscSchool school(n);
  shoal::DelaunayNeighbours never, every;  // both repair
  never.set_rebuild_every(0);
  every.set_rebuild_every(state.range(2));
  shoal::NeighbourGraph<Kokkos::HostSpace> a, b;
  const int last = std::min(steps, 1000);
  double never_s = 0, every_s = 0, never_last = 0, every_last = 0;
  for (auto _ : state) {
    for (int k = 1; k <= steps; ++k) {
      school.step();
      auto timed = [&](shoal::DelaunayNeighbours& dn, shoal::NeighbourGraph<Kokkos::HostSpace>& g) {
        Kokkos::Timer timer;
        dn.build(school.x, school.y, g);
        return timer.seconds();
      };
      double t_never, t_every;
      if (k % 2) {  // each first on every other step: the first call evicts the second's lines
        t_never = timed(never, a);
        t_every = timed(every, b);
      } else {
        t_every = timed(every, b);
        t_never = timed(never, a);
      }
      never_s += t_never;
      every_s += t_every;
      if (k > steps - last) {
        never_last += t_never;
        every_last += t_every;
      }
      if (k % 500 == 0) {
        std::fprintf(stderr, "step %5d  never %.2f ms  every %.2f ms (%lld reorders)\n", k,
                     1e3 * never_s / 500, 1e3 * every_s / 500,
                     (long long)every.counters().reorders);
        never_s = every_s = 0;
      }
    }
    state.SetIterationTime(every_last / last);
  }
  state.counters["never_ms"] = 1e3 * never_last / last;
  state.counters["every_ms"] = 1e3 * every_last / last;
  state.counters["reorders"] = double(every.counters().reorders);
  state.counters["fallbacks"] = double(every.counters().fallbacks + never.counters().fallbacks);
}

void delaunay_repair_phases(benchmark::State& state) { repair_phases(state, false); }
void delaunay_repair_phases_morton(benchmark::State& state) { repair_phases(state, true); }

BENCHMARK(delaunay_repair_phases)
    ->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(delaunay_repair_phases_morton)
    ->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(delaunay_repair_aged)
    ->Args({1000, 600, 250})  // the smoke test's
    ->ArgsProduct({{100000, 1000000}, {3000}, {250, 500, 1000}})
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
