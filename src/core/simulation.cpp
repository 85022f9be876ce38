#include "shoal/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "kernels/flow.hpp"
#include "kernels/fmm.hpp"
#include "kernels/flow_switch.hpp"
#include "kernels/spatial_order.hpp"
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
                                       Overlap overlap, std::int64_t sort_every)
    : space_(std::move(space)),
      params_(params),
      seed_(seed),
      step_(initial.step),
      sort_every_(sort_every_for(sort_every, std::int64_t(initial.size()))),
      delaunay_(delaunay),
      overlap_(overlap == Overlap::on ||
               (overlap == Overlap::automatic &&
                !Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible)) {
  const std::size_t n = initial.size();
  if (sort_every_ < 0) throw std::invalid_argument("Simulation: sort_every must be >= 0");
  id_ = alloc<Kokkos::View<int*, memory_space>>("id", n);
  fill_identity(space_, id_);
  x_ = to_device<View>("x", initial.x);
  y_ = to_device<View>("y", initial.y);
  theta_ = to_device<View>("theta", initial.theta);
  cos_theta_ = alloc<View>("cos_theta", n);
  sin_theta_ = alloc<View>("sin_theta", n);
  c_re_ = alloc<View>("c_re", n);
  c_im_ = alloc<View>("c_im", n);
  vision_rate_ = alloc<View>("vision_rate", n);
  flow_ = FlowField<memory_space>(n);
  if (params_.I_f == 0) {
    // Without flow every term is 0 (or -0, which adds to the update as 0): the step leaves the
    // flow out, and the field stays zero (the switch scales it, nothing else writes it).
    Kokkos::deep_copy(space_, flow_.u, 0.0);
    Kokkos::deep_copy(space_, flow_.v, 0.0);
    Kokkos::deep_copy(space_, flow_.dw_re, 0.0);
    Kokkos::deep_copy(space_, flow_.dw_im, 0.0);
  }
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
  // Without flow (I_f = 0) the field stays the zeros the constructor wrote: the same run, without
  // its most expensive part (Table S1's and the mills' runs without flow).
  if (params_.I_f != 0) {
    dipole_strengths<ES, MS>(space_, params_.I_f, cos_theta_, sin_theta_, c_re_, c_im_);
    if (fmm_) {
      fmm_->compute(space_, x_, y_, c_re_, c_im_, flow_);
    } else {
      direct_flow<ES, MS>(space_, x_, y_, c_re_, c_im_, flow_);
    }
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

  // The switch needs the neighbours, so it comes after them; at H = 0 nothing is touched.
  if (params_.flow_switch_distance > 0) {
    apply_flow_switch<ES, MS>(space_, params_.flow_switch_distance, x_, y_, graph_, flow_);
    lap(timings_.flow);
  }

  vision<ES, MS>(space_, params_.I_a, params_.gamma,
                 HeadingViews<MS>{x_, y_, cos_theta_, sin_theta_}, graph_, vision_rate_);
  lap(timings_.vision);
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::permute(Kokkos::View<const int*, memory_space> from) {
  using MS = memory_space;
  const int n = int(x_.extent(0));
  // Gathered, then copied back into the same Views: the host mirrors and any view of them stay
  // valid.
  View sorted = alloc<View>("sorted", n);
  for (View v : {x_, y_, theta_}) {
    gather<ExecutionSpace, double, MS>(space_, from, v, sorted);
    Kokkos::deep_copy(space_, v, sorted);
  }
  Kokkos::View<int*, MS> id = alloc<Kokkos::View<int*, MS>>("id_sorted", n);
  gather<ExecutionSpace, int, MS>(space_, from, id_, id);
  Kokkos::deep_copy(space_, id_, id);

  // The last step's triangulation holds the old slots: relabelled, so the repair goes on.
  auto from_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), from);
  std::vector<int> slot_of(n);
  for (int k = 0; k < n; ++k) slot_of[from_host(k)] = k;
  delaunay_.relabel(slot_of);
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::sort_spatially() {
  Kokkos::View<int*, memory_space> from("shoal::simulation::from", x_.extent(0));
  if (morton_order<ExecutionSpace, memory_space>(space_, x_, y_, from)) permute(from);
}

template <class ExecutionSpace>
template <class Noise>
void Simulation<ExecutionSpace>::advance(const Noise& noise) {
  if (sort_every_ > 0 && step_ % sort_every_ == 0) {
    Kokkos::Timer timer;
    sort_spatially();
    space_.fence();
    timings_.sort += timer.seconds();
  }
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
  advance(CounterNoise<memory_space>{seed_, step_, id_});
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::step_with_noise(Kokkos::View<const double*, memory_space> xi) {
  // xi is by original index; the step reads it by slot.
  Kokkos::View<double*, memory_space> by_slot(
      Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::simulation::xi"), xi.extent(0));
  gather<ExecutionSpace, double, memory_space>(space_, id_, xi, by_slot);
  advance(GivenNoise<memory_space>{by_slot});
}

template <class ExecutionSpace>
std::vector<std::int64_t> Simulation<ExecutionSpace>::order() const {
  auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), id_);
  return std::vector<std::int64_t>(id.data(), id.data() + id.extent(0));
}

template <class ExecutionSpace>
void Simulation<ExecutionSpace>::set_order(const std::vector<std::int64_t>& ids) {
  const std::size_t n = x_.extent(0);
  std::vector<std::int64_t> identity;
  const std::vector<std::int64_t>& wanted = ids.empty() ? identity : ids;
  if (ids.empty()) {
    identity.resize(n);
    for (std::size_t i = 0; i < n; ++i) identity[i] = std::int64_t(i);
  }
  if (wanted.size() != n) throw std::invalid_argument("Simulation::set_order: wrong length");
  std::vector<char> seen(n, 0);
  for (const std::int64_t i : wanted) {
    if (i < 0 || std::size_t(i) >= n || seen[i])
      throw std::invalid_argument("Simulation::set_order: not a permutation");
    seen[i] = 1;
  }
  // Slot k takes the swimmer now in the slot that holds wanted[k].
  const std::vector<std::int64_t> now = order();
  std::vector<int> slot_now(n);
  for (std::size_t k = 0; k < n; ++k) slot_now[now[k]] = int(k);
  Kokkos::View<int*, Kokkos::HostSpace> from_host("shoal::simulation::from", n);
  for (std::size_t k = 0; k < n; ++k) from_host(k) = slot_now[wanted[k]];
  permute(Kokkos::create_mirror_view_and_copy(memory_space(), from_host));
}

template <class ExecutionSpace>
HostState Simulation<ExecutionSpace>::state() const {
  const std::vector<double> x = to_host(x_), y = to_host(y_), theta = to_host(theta_);
  const std::vector<std::int64_t> id = order();
  HostState s;
  s.x.resize(x.size());
  s.y.resize(y.size());
  s.theta.resize(theta.size());
  for (std::size_t k = 0; k < id.size(); ++k) {
    s.x[id[k]] = x[k];
    s.y[id[k]] = y[k];
    s.theta[id[k]] = theta[k];
  }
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
