#include "shoal/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <string>
#include <type_traits>

#include "kernels/flow.hpp"
#include "kernels/fmm.hpp"
#include "kernels/observables.hpp"
#include "kernels/update.hpp"
#include "kernels/vision.hpp"

namespace shoal {

NonFiniteState::NonFiniteState(std::int64_t step_)
    : std::runtime_error("the state became non-finite (NaN or infinite position) at step " +
                         std::to_string(step_)),
      step(step_) {}

namespace {

template <class View>
View alloc(const std::string& name, std::size_t n) {
  return View(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::simulation::" + name), n);
}

template <class View>
View to_device(const std::string& name, const std::vector<double>& values) {
  View v = alloc<View>(name, values.size());
  Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> host(
      values.data(), values.size());
  Kokkos::deep_copy(v, host);
  return v;
}

template <class View>
std::vector<double> to_host(const View& v) {
  std::vector<double> values(v.extent(0));
  Kokkos::View<double*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> host(
      values.data(), values.size());
  Kokkos::deep_copy(host, v);
  return values;
}

}  // namespace

template <class ExecutionSpace>
Simulation<ExecutionSpace>::Simulation(ExecutionSpace space, ModelParameters params,
                                       std::uint64_t seed, const HostState& initial,
                                       FlowMethod flow_method, DelaunayMethod delaunay,
                                       Overlap overlap)
    : space_(std::move(space)),
      params_(params),
      seed_(seed),
      step_(initial.step),
      delaunay_(delaunay),
      overlap_(overlap == Overlap::on ||
               (overlap == Overlap::automatic &&
                (!Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible ||
                 std::int64_t(initial.size()) >= overlap_auto_from))) {
  const std::size_t n = initial.size();
  x_ = to_device<View>("x", initial.x);
  y_ = to_device<View>("y", initial.y);
  theta_ = to_device<View>("theta", initial.theta);
  cos_theta_ = alloc<View>("cos_theta", n);
  sin_theta_ = alloc<View>("sin_theta", n);
  c_re_ = alloc<View>("c_re", n);
  c_im_ = alloc<View>("c_im", n);
  vision_rate_ = alloc<View>("vision_rate", n);
  flow_ = FlowField<memory_space>(n);
  if (flow_method.uses_fmm(std::int64_t(n))) {
    fmm_ = std::make_shared<FmmFlow<ExecutionSpace>>(FmmParameters{flow_method.tolerance});
  }
  // On the CPU backends the mirrors are the device Views themselves: nothing is copied.
  x_host_ = Kokkos::create_mirror_view(x_);
  y_host_ = Kokkos::create_mirror_view(y_);
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::compute_rates() {
  using MS = memory_space;
  using ES = ExecutionSpace;
  Kokkos::Timer timer;
  auto lap = [&](double& part) {
    space_.fence();
    const double seconds = timer.seconds();
    part += seconds;
    timer.reset();
    return seconds;
  };

  // The neighbours and the flow are undefined at a NaN or infinite position (CGAL's predicates
  // may loop there): stop before either starts.
  if (count_non_finite<ES, MS>(space_, x_, y_) > 0) throw NonFiniteState(step_);
  Kokkos::deep_copy(space_, x_host_, x_);
  Kokkos::deep_copy(space_, y_host_, y_);
  lap(timings_.positions_to_host);

  // The Delaunay reads the host positions and writes the host graph; the flow reads the device
  // positions and headings and writes the flow field. Neither touches the other's data, so
  // running them at once gives the same numbers as running them one after the other.
  double delaunay_seconds = 0;
  auto find_neighbours = [&] {
    Kokkos::Timer t;
    delaunay_.build(x_host_, y_host_, graph_host_);
    delaunay_seconds = t.seconds();
  };
  // A thread a step: its start (tens of µs, and the repair's OpenMP team) is small beside the
  // steps that overlap by default (10^5 fish and more on a CPU, 80 ms and more).
  std::future<void> neighbours;
  if (overlap_) {
    neighbours = std::async(std::launch::async, find_neighbours);
  } else {
    find_neighbours();
    timer.reset();
  }

  headings<ES, MS>(space_, theta_, cos_theta_, sin_theta_);
  dipole_strengths<ES, MS>(space_, params_.I_f, cos_theta_, sin_theta_, c_re_, c_im_);
  if (fmm_) {
    fmm_->compute(space_, x_, y_, c_re_, c_im_, flow_);
  } else {
    direct_flow<ES, MS>(space_, x_, y_, c_re_, c_im_, flow_);
  }
  const double flow_seconds = lap(timings_.flow);
  if (overlap_) {
    neighbours.get();  // rethrows the Delaunay's exceptions (CoincidentSwimmers)
    // Both parts ran in this section's wall time: the excess is their overlap.
    const double section = flow_seconds + timer.seconds();
    timings_.overlapped += std::max(0.0, flow_seconds + delaunay_seconds - section);
    timer.reset();
  }
  timings_.delaunay += delaunay_seconds;

  if constexpr (std::is_same_v<MS, Kokkos::HostSpace>) {
    graph_ = graph_host_;
  } else {
    if (graph_.offsets.extent(0) != graph_host_.offsets.extent(0)) {
      graph_.offsets = Kokkos::View<int*, MS>("shoal::simulation::offsets",
                                              graph_host_.offsets.extent(0));
    }
    if (graph_.indices.extent(0) < graph_host_.indices.extent(0)) {
      graph_.indices = Kokkos::View<int*, MS>("shoal::simulation::indices",
                                              graph_host_.indices.extent(0));
    }
    Kokkos::deep_copy(space_, graph_.offsets, graph_host_.offsets);
    Kokkos::deep_copy(space_,
                      Kokkos::subview(graph_.indices,
                                      Kokkos::make_pair(std::size_t(0),
                                                        graph_host_.indices.extent(0))),
                      graph_host_.indices);
  }
  lap(timings_.graph_to_device);

  vision<ES, MS>(space_, params_.I_a, params_.gamma,
                 HeadingViews<MS>{x_, y_, cos_theta_, sin_theta_}, graph_, vision_rate_);
  lap(timings_.vision);
}

template <class ExecutionSpace>
template <class Noise>
void Simulation<ExecutionSpace>::advance(const Noise& noise) {
  compute_rates();
  Kokkos::Timer timer;
  euler_maruyama_step<ExecutionSpace, memory_space>(
      space_, params_.dt, params_.I_n, SchoolViews<memory_space>{x_, y_, theta_}, cos_theta_,
      sin_theta_, vision_rate_, flow_, noise);
  space_.fence();
  timings_.update += timer.seconds();
  ++timings_.steps;
  ++step_;
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::step() {
  advance(CounterNoise{seed_, step_});
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::step_with_noise(Kokkos::View<const double*, memory_space> xi) {
  advance(GivenNoise<memory_space>{xi});
}

template <class ExecutionSpace>
HostState Simulation<ExecutionSpace>::state() const {
  HostState s;
  s.x = to_host(x_);
  s.y = to_host(y_);
  s.theta = to_host(theta_);
  s.step = step_;
  s.time = time();
  return s;
}

template <class ExecutionSpace>
double Simulation<ExecutionSpace>::polarization() const {
  return shoal::polarization<ExecutionSpace, memory_space>(space_, theta_);
}

template <class ExecutionSpace>
Vector2 Simulation<ExecutionSpace>::mean_velocity() {
  compute_rates();
  return shoal::mean_velocity<ExecutionSpace, memory_space>(space_, theta_, flow_);
}

#ifdef KOKKOS_ENABLE_SERIAL
template class Simulation<Kokkos::Serial>;
#endif
#ifdef KOKKOS_ENABLE_OPENMP
template class Simulation<Kokkos::OpenMP>;
#endif
#ifdef KOKKOS_ENABLE_CUDA
template class Simulation<Kokkos::Cuda>;
#endif

}  // namespace shoal
