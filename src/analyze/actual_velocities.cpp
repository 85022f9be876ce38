// The actual velocities v = p + U of a frame's fish, with the flow U summed as the run summed it.
#include <cmath>

#include "analyze_phases.hpp"
#include "kernels/flow.hpp"
#include "kernels/flow_switch.hpp"
#include "kernels/fmm.hpp"
#include "kernels/update.hpp"
#include "shoal/core/simulation.hpp"

namespace shoal::analysis::analyze_phases {

using Space = Kokkos::DefaultExecutionSpace;
using Memory = Space::memory_space;

/// The FMM of a run that summed its flow by one (null in ActualVelocities: the direct sum).
struct ActualVelocities::Flow {
  explicit Flow(double tolerance) : fmm(FmmParameters{tolerance}) {}
  FmmFlow<Space> fmm;
};

ActualVelocities::ActualVelocities(const RunInfo& info)
    : I_f_(std::isnan(info.params.I_f) ? 0.0 : info.params.I_f),
      switch_distance_(info.params.flow_switch_distance) {
  const FlowMethod method =
      FlowMethod::named(info.flow, info.flow_tol > 0 ? info.flow_tol : FlowMethod{}.tolerance);
  if (method.uses_fmm(info.N))
    flow_ = std::make_unique<Flow>(method.tolerance);
}

ActualVelocities::~ActualVelocities() = default;

Velocities ActualVelocities::operator()(const HostState& s,
                                        const NeighbourGraph<Kokkos::HostSpace>& graph) {
  using View = Kokkos::View<double*, Memory>;
  const std::size_t n = s.size();
  auto to_device = [](const char* label, const std::vector<double>& values) {
    View v(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)), values.size());
    Kokkos::deep_copy(v, Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(
                             values.data(), values.size()));
    return v;
  };
  const Space space;
  const View x = to_device("shoal::analyze::x", s.x), y = to_device("shoal::analyze::y", s.y),
             theta = to_device("shoal::analyze::theta", s.theta);
  const View c("shoal::analyze::cos", n), sn("shoal::analyze::sin", n),
      c_re("shoal::analyze::c_re", n), c_im("shoal::analyze::c_im", n);
  Velocities out{std::vector<double>(n), std::vector<double>(n)};
  if (I_f_ == 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      out.x[i] = std::cos(s.theta[i]);
      out.y[i] = std::sin(s.theta[i]);
    }
    return out;
  }
  FlowField<Memory> flow(n);
  headings<Space, Memory>(space, theta, c, sn);
  dipole_strengths<Space, Memory>(space, I_f_, c, sn, c_re, c_im);
  if (flow_) {
    flow_->fmm.compute(space, x, y, c_re, c_im, flow);
  } else {
    direct_flow<Space, Memory>(space, x, y, c_re, c_im, flow);
  }
  if (switch_distance_ > 0) {
    // Copied as the simulation copies its graph (a GPU's Views are not the host's).
    const NeighbourGraph<Memory> on_device{
        Kokkos::View<int*, Memory>("shoal::analyze::offsets", graph.offsets.extent(0)),
        Kokkos::View<int*, Memory>("shoal::analyze::indices", graph.indices.extent(0))};
    Kokkos::deep_copy(space, on_device.offsets, graph.offsets);
    Kokkos::deep_copy(space, on_device.indices, graph.indices);
    apply_flow_switch<Space, Memory>(space, switch_distance_, x, y, on_device, flow);
  }
  const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flow.u);
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flow.v);
  for (std::size_t i = 0; i < n; ++i) {
    out.x[i] = std::cos(s.theta[i]) + u(i);
    out.y[i] = std::sin(s.theta[i]) + v(i);
  }
  return out;
}

}  // namespace shoal::analysis::analyze_phases
