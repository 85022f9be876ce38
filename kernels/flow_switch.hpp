#pragma once
// The flow's short-distance switch, an option (MODEL.md §2, "The short-distance switch"): with
// H > 0, U_i and Omega_i of swimmer i are multiplied by
//   f_i = 1 / (1 + exp(10 (H - d_i) / H)),
// d_i the distance from i to its nearest neighbour, which is always one of its Delaunay
// (Voronoi) neighbours, so the step's neighbour list gives it without another search.
// Omega_i is linear in w'_i, so scaling the FlowField (U and w') scales both, for the direct sum
// and the FMM alike.
#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/neighbour_graph.hpp"

namespace shoal {

/// f(d) = 1 / (1 + exp(10 (H - d) / H)), H > 0. The exponent is at most 10 (d >= 0): no overflow.
KOKKOS_INLINE_FUNCTION double flow_switch_factor(double d, double H) {
  return 1.0 / (1.0 + ::exp(10.0 * (H - d) / H));
}

/// Multiplies each swimmer's U and w' by f(d_i), d_i from the neighbour graph. A swimmer without
/// neighbours (N = 1) keeps its flow (d = infinity, f = 1). H must be > 0: H = 0 (the model as
/// written) skips this call altogether, so that the run is bit for bit the one without it.
template <class ExecutionSpace, class MemorySpace>
void apply_flow_switch(ExecutionSpace const& space, double H,
                       Kokkos::View<const double*, MemorySpace> x,
                       Kokkos::View<const double*, MemorySpace> y,
                       NeighbourGraph<MemorySpace> const& graph,
                       FlowField<MemorySpace> const& flow) {
  auto offsets = graph.offsets;
  auto indices = graph.indices;
  auto u = flow.u;
  auto v = flow.v;
  auto dw_re = flow.dw_re;
  auto dw_im = flow.dw_im;
  Kokkos::parallel_for(
      "shoal::flow::switch", Kokkos::RangePolicy<ExecutionSpace>(space, 0, x.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        double nearest2 = -1.0;  // none yet
        for (int k = offsets(i); k < offsets(i + 1); ++k) {
          const int j = indices(k);
          const double dx = x(i) - x(j), dy = y(i) - y(j);
          const double r2 = dx * dx + dy * dy;
          if (nearest2 < 0.0 || r2 < nearest2) nearest2 = r2;
        }
        if (nearest2 < 0.0) return;
        const double f = flow_switch_factor(::sqrt(nearest2), H);
        u(i) *= f;
        v(i) *= f;
        dw_re(i) *= f;
        dw_im(i) *= f;
      });
}

}  // namespace shoal
