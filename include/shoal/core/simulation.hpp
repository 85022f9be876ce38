#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/neighbour_graph.hpp"
#include "kernels/observables.hpp"
#include "shoal/neighbours/delaunay.hpp"
#include "shoal/core/parameters.hpp"
#include "shoal/core/state.hpp"

namespace shoal {

/// Thrown when a position becomes NaN or infinite; `step` is the first step that shows it.
struct NonFiniteState : std::runtime_error {
  explicit NonFiniteState(std::int64_t step);
  std::int64_t step;
};

/// \brief Seconds spent in each part of the steps taken so far.
struct StepTimings {
  double positions_to_host = 0, delaunay = 0, graph_to_device = 0, vision = 0, flow = 0,
         update = 0;
  double sort = 0;  // the re-sorts into spatial order (Simulation), counted in no other part
  /// Where the Delaunay ran alongside the flow (Overlap): the time both ran at once, counted in
  /// `delaunay` and in `flow` alike. The step's wall time is the sum of the parts less this.
  double overlapped = 0;
  std::int64_t steps = 0;
};

template <class ExecutionSpace>
class FmmFlow;  // kernels/fmm.hpp

/// `--flow auto` sums directly below this many swimmers and by the FMM from there on (measured
/// with perf/bench_fmm.cpp against flow_kernel on this project's 2-core machine, 2 threads, at
/// tolerance 1e-10).
constexpr std::int64_t fmm_auto_crossover = 2500;

/// \brief How the flow is summed: the direct sum, the FMM (kernels/fmm.hpp) at a tolerance, or
/// `automatic`: the direct sum below fmm_auto_crossover swimmers, the FMM from there on.
struct FlowMethod {
  enum Kind { direct, fmm, automatic } kind = direct;
  double tolerance = default_flow_tolerance;  // the FMM's (fmm_order_for)

  /// Whether a school of n swimmers uses the FMM.
  bool uses_fmm(std::int64_t n) const {
    return kind == fmm || (kind == automatic && n >= fmm_auto_crossover);
  }

  /// The method a name gives (`--flow` and the trajectory's `flow`): "direct", "fmm", and
  /// anything else (`auto`, or no record) the automatic choice.
  static FlowMethod named(const std::string& name, double tolerance) {
    return {name == "direct" ? direct : name == "fmm" ? fmm : automatic, tolerance};
  }
};

/// \brief Whether a step finds the neighbours (host Delaunay, on a thread of its own) while the
/// flow is summed. They read the same positions and write disjoint data, so the numbers are the
/// same either way. `automatic`: on where the flow runs on a device, whose host is idle meanwhile;
/// off on the CPU backends, where the two share the cores (perf/bench_fmm.cpp's whole_step_fmm,
/// FMM at the default tolerance and repair, 2 threads on this project's 2-core machine: from 10^4
/// to 10^6 swimmers the overlap gains nothing beyond the noise and costs up to 20 % at some sizes).
enum class Overlap { automatic, on, off };

/// \brief How often the simulation re-sorts its swimmers into Morton order (Simulation): every
/// this many steps, at the steps that are multiples of it; 0: never (index order).
/// sort_every_automatic resolves by N (sort_every_for).
constexpr std::int64_t sort_every_automatic = -1;
/// Measured with perf/bench_fmm.cpp (whole_step_order, one thread, docs/performance.md,
/// "Swimmers in spatial order"): every 10 steps the vision sum is 1.5x faster at 10^5 and 6.8x at 10^6 (the step
/// 0.90x); below 10^5 the arrays fit the cache and the step gains nothing measurable. A re-sort
/// every step costs more (each relabelling re-reads the graph); every 10 and 100 are alike.
constexpr std::int64_t sort_auto_from = 100000;
constexpr std::int64_t sort_auto_every = 10;
/// The steps between re-sorts that `automatic` gives n swimmers.
inline std::int64_t sort_every_for(std::int64_t requested, std::int64_t n) {
  if (requested != sort_every_automatic) return requested;
  return n >= sort_auto_from ? sort_auto_every : 0;
}

/// \brief The school on one execution space, stepped by explicit Euler-Maruyama (MODEL.md §2).
/// One step: positions -> host -> Delaunay neighbours (alongside the flow, Overlap) -> graph ->
/// device -> vision -> update. The noise of step s for swimmer i is the counter-based draw
/// (seed, s, i).
///
/// Spatial order: every sort_every steps (at the start of the steps that are its multiples) the
/// swimmers are re-sorted by the Morton code of their position, so that neighbours in the school
/// are near in memory (the Delaunay and the vision sum stream rather than miss). A swimmer keeps
/// its original index i (ids()): its noise, state(), and so the frames, are by i. The order is a
/// function of the positions and the order before (a stable sort), the same on every thread count
/// and backend; it changes the order of the flow's and the vision's sums, so their rounding.
template <class ExecutionSpace>
class Simulation {
 public:
  using memory_space = typename ExecutionSpace::memory_space;
  using View = Kokkos::View<double*, memory_space>;

  /// `delaunay`: how each step finds the neighbours (the same graph either way, so the same run).
  Simulation(ExecutionSpace space, ModelParameters params, std::uint64_t seed,
             const HostState& initial, FlowMethod flow_method = {},
             DelaunayMethod delaunay = DelaunayMethod::repair,
             Overlap overlap = Overlap::automatic,
             std::int64_t sort_every = sort_every_automatic);

  /// Advances one step. Throws NonFiniteState or CoincidentSwimmers.
  void step();
  /// One step whose noise is the given draws (one per swimmer, in the space's memory).
  void step_with_noise(Kokkos::View<const double*, memory_space> xi);

  /// The current state, copied to the host, in the swimmers' original numbering.
  HostState state() const;
  /// The original index of the swimmer in each slot of the Views below (a checkpoint's `order`).
  std::vector<std::int64_t> order() const;
  /// Puts the swimmers in this order (from order(): a restart); the identity where empty.
  void set_order(const std::vector<std::int64_t>& ids);
  /// Steps between re-sorts (0: never); while 0 and never set_order'ed, slot i is swimmer i.
  std::int64_t sort_every() const { return sort_every_; }
  /// The current state in the space's memory, in the simulation's order (ids(); the original
  /// one where sort_every() is 0): each step updates these Views in place, so that a view of them
  /// (the Python bindings' numpy arrays) follows the school.
  Kokkos::View<const double*, memory_space> x() const { return x_; }
  Kokkos::View<const double*, memory_space> y() const { return y_; }
  Kokkos::View<const double*, memory_space> theta() const { return theta_; }
  Kokkos::View<const int*, memory_space> ids() const { return id_; }
  double polarization() const;
  Vector2 mean_velocity();  // recomputes the flow of the current state
  std::int64_t step_count() const { return step_; }
  double time() const { return double(step_) * params_.dt; }
  const ModelParameters& parameters() const { return params_; }
  const StepTimings& timings() const { return timings_; }
  const DelaunayCounters& delaunay_counters() const { return delaunay_.counters(); }
  /// Whether the flow is summed by the FMM (else directly).
  bool uses_fmm() const { return fmm_ != nullptr; }
  /// Whether the Delaunay runs alongside the flow (Overlap).
  bool overlaps() const { return overlap_; }

  /// The right-hand sides of the current state without stepping: neighbours, vision rate V,
  /// flow; read them through the accessors below (in the simulation's order, as x()).
  void compute_rates();
  /// U and w' at each swimmer, times the short-distance switch's f_i where it is on (H > 0).
  const FlowField<memory_space>& flow() const { return flow_; }
  Kokkos::View<const double*, memory_space> vision_rate() const { return vision_rate_; }
  const NeighbourGraph<memory_space>& neighbours() const { return graph_; }
  Kokkos::View<const double*, memory_space> cos_theta() const { return cos_theta_; }
  Kokkos::View<const double*, memory_space> sin_theta() const { return sin_theta_; }

 private:
  template <class Noise>
  void advance(const Noise& noise);
  void sort_spatially();
  void permute(Kokkos::View<const int*, memory_space> from);  // slot k takes slot from(k)

  ExecutionSpace space_;
  ModelParameters params_;
  std::uint64_t seed_;
  std::int64_t step_ = 0;
  std::int64_t sort_every_ = 0;
  Kokkos::View<int*, memory_space> id_;  // the original index of the swimmer in each slot
  View x_, y_, theta_, cos_theta_, sin_theta_, c_re_, c_im_, vision_rate_;
  typename View::HostMirror x_host_, y_host_;
  FlowField<memory_space> flow_;
  std::shared_ptr<FmmFlow<ExecutionSpace>> fmm_;  // null: the direct sum
  DelaunayNeighbours delaunay_;
  bool overlap_ = false;
  NeighbourGraph<Kokkos::HostSpace> graph_host_;
  NeighbourGraph<memory_space> graph_;
  StepTimings timings_;
};

}  // namespace shoal
