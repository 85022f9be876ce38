#pragma once
// The vision term (MODEL.md §2): swimmer i turns toward and aligns with its Voronoi neighbours,
// weighted to the front. With d_ij = x_j - x_i, r_ij = |d_ij|:
//   w_ij = 1 + gamma (d_ij . p_i) / r_ij,
//   V_i  = sum_j w_ij (d_ij . p_i_perp + I_a sin(theta_j - theta_i)) / sum_j w_ij,
// and V_i = 0 where the weights sum to zero. No angle is ever formed: sin(theta_j - theta_i)
// comes from the stored cosines and sines.
#include <Kokkos_Core.hpp>

#include "kernels/neighbour_graph.hpp"

namespace shoal {

/// The weighted sums over one swimmer's neighbours.
struct VisionSums {
  double weight = 0.0;      // sum_j w_ij
  double attraction = 0.0;  // sum_j w_ij r_ij sin(theta_ij)
  double alignment = 0.0;   // sum_j w_ij sin(theta_j - theta_i)
};

template <class MemorySpace>
struct HeadingViews {
  Kokkos::View<const double*, MemorySpace> x, y, cos_theta, sin_theta;
};

template <class MemorySpace>
KOKKOS_INLINE_FUNCTION VisionSums vision_sums(int i, double gamma,
                                              HeadingViews<MemorySpace> const& s,
                                              NeighbourGraph<MemorySpace> const& graph) {
  VisionSums sums;
  const double xi = s.x(i), yi = s.y(i);
  const double ci = s.cos_theta(i), si = s.sin_theta(i);
  for (int k = graph.offsets(i); k < graph.offsets(i + 1); ++k) {
    const int j = graph.indices(k);
    const double dx = s.x(j) - xi;
    const double dy = s.y(j) - yi;
    const double r = ::sqrt(dx * dx + dy * dy);
    const double weight = 1.0 + gamma * (dx * ci + dy * si) / r;
    sums.weight += weight;
    sums.attraction += weight * (dy * ci - dx * si);
    sums.alignment += weight * (s.sin_theta(j) * ci - s.cos_theta(j) * si);
  }
  return sums;
}

KOKKOS_INLINE_FUNCTION double vision_rate(VisionSums const& sums, double I_a) {
  return sums.weight != 0.0 ? (sums.attraction + I_a * sums.alignment) / sums.weight : 0.0;
}

/// V_i for every swimmer.
template <class ExecutionSpace, class MemorySpace>
void vision(ExecutionSpace const& space, double I_a, double gamma,
            HeadingViews<MemorySpace> const& school, NeighbourGraph<MemorySpace> const& graph,
            Kokkos::View<double*, MemorySpace> rate) {
  Kokkos::parallel_for(
      "shoal::vision::rate", Kokkos::RangePolicy<ExecutionSpace>(space, 0, rate.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        rate(i) = vision_rate(vision_sums(i, gamma, school, graph), I_a);
      });
}

}  // namespace shoal
