#pragma once
// What several benchmarks share: a school's dipoles on the device, and the timing of whole steps.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/update.hpp"
#include "shoal/core/simulation.hpp"

namespace shoal::bench {

/// The positions and dipole strengths (I_f = 0.01) of a school, in Space's memory.
template <class Space>
struct Dipoles {
  using View = Kokkos::View<double*, typename Space::memory_space>;
  View x, y, c_re, c_im;

  explicit Dipoles(const HostState& school) {
    using Memory = typename Space::memory_space;
    const std::size_t n = school.size();
    auto copy = [](const char* label, const std::vector<double>& values) {
      View v(std::string(label), values.size());
      auto h = Kokkos::create_mirror_view(v);
      for (std::size_t i = 0; i < values.size(); ++i) h(i) = values[i];
      Kokkos::deep_copy(v, h);
      return v;
    };
    x = copy("x", school.x);
    y = copy("y", school.y);
    const View theta = copy("theta", school.theta);
    View c("c", n), s("s", n);
    c_re = View("c_re", n);
    c_im = View("c_im", n);
    Space space;
    headings<Space, Memory>(space, theta, c, s);
    dipole_strengths<Space, Memory>(space, 0.01, c, s, c_re, c_im);
    space.fence();
  }
};

/// Times sim.step() per iteration after one warm-up step (the first allocations) and reports
/// the parts of a step in ms.
template <class Space>
void time_steps(benchmark::State& state, Simulation<Space>& sim) {
  // Timed from the third step: the first triangulates afresh, the second is the first repair,
  // which allocates the repair's buffers (a long run's steps are the ones after).
  sim.step();
  sim.step();
  const StepTimings before = sim.timings();
  const DelaunayCounters delaunay_before = sim.delaunay_counters();
  for (auto _ : state) {
    Kokkos::Timer timer;
    sim.step();
    state.SetIterationTime(timer.seconds());
  }
  const StepTimings& t = sim.timings();
  const double steps = double(t.steps - before.steps);
  auto ms = [&](double after, double start) { return 1e3 * (after - start) / steps; };
  state.counters["delaunay_ms"] = ms(t.delaunay, before.delaunay);
  state.counters["copies_ms"] = ms(t.positions_to_host + t.graph_to_device,
                                   before.positions_to_host + before.graph_to_device);
  state.counters["vision_ms"] = ms(t.vision, before.vision);
  state.counters["flow_ms"] = ms(t.flow, before.flow);
  state.counters["update_ms"] = ms(t.update, before.update);
  state.counters["overlapped_ms"] = ms(t.overlapped, before.overlapped);
  state.counters["sort_ms"] = ms(t.sort, before.sort);
  // The Delaunay's phases (DelaunayCounters).
  const DelaunayCounters& d = sim.delaunay_counters();
  state.counters["dt_rebuild_ms"] = ms(d.rebuild_seconds, delaunay_before.rebuild_seconds);
  state.counters["dt_search_ms"] = ms(d.search_seconds, delaunay_before.search_seconds);
  state.counters["dt_flip_ms"] = ms(d.flip_seconds, delaunay_before.flip_seconds);
  state.counters["dt_move_ms"] = ms(d.move_seconds, delaunay_before.move_seconds);
  state.counters["dt_rows_ms"] = ms(d.rows_seconds, delaunay_before.rows_seconds);
  // Its serial part, and its threads' work summed over them (thread-ms): Amdahl's terms.
  state.counters["dt_serial_ms"] = state.counters["delaunay_ms"] -
                                   ms(d.parallel_seconds, delaunay_before.parallel_seconds);
  state.counters["dt_busy_ms"] = ms(d.busy_thread_seconds, delaunay_before.busy_thread_seconds);
}

}  // namespace shoal::bench
