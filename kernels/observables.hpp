#pragma once
// Reductions over the school: polarization P = |sum_j p_j| / N and the mean velocity
// <v> = sum_j (p_j + U_j) / N. They are written to the trajectory, which must not depend on the
// thread count, so the sums are taken in a fixed order: fixed blocks summed in parallel, each
// block in index order, then the block sums in order.
#include <cmath>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"

namespace shoal {

struct Vector2 {
  double x = 0.0, y = 0.0;
};

/// sum_i term(i) over [0, n) in an order that depends on n alone.
template <class ExecutionSpace, class Term>
Vector2 fixed_order_sum(ExecutionSpace const& space, int n, Term const& term) {
  constexpr int block = 2048;
  const int blocks = (n + block - 1) / block;
  using MemorySpace = typename ExecutionSpace::memory_space;
  Kokkos::View<double* [2], MemorySpace> partial(
      Kokkos::view_alloc(space, Kokkos::WithoutInitializing, "shoal::observables::partial"),
      blocks);
  Kokkos::parallel_for(
      "shoal::observables::block_sums", Kokkos::RangePolicy<ExecutionSpace>(space, 0, blocks),
      KOKKOS_LAMBDA(const int b) {
        double sx = 0.0, sy = 0.0;
        const int end = (b + 1) * block < n ? (b + 1) * block : n;
        for (int i = b * block; i < end; ++i) {
          const Vector2 t = term(i);
          sx += t.x;
          sy += t.y;
        }
        partial(b, 0) = sx;
        partial(b, 1) = sy;
      });
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), partial);
  Vector2 sum;
  for (int b = 0; b < blocks; ++b) {
    sum.x += host(b, 0);
    sum.y += host(b, 1);
  }
  return sum;
}

/// P = |sum_j (cos theta_j, sin theta_j)| / N.
template <class ExecutionSpace, class MemorySpace>
double polarization(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> theta) {
  const int n = int(theta.extent(0));
  if (n == 0) return 0.0;
  const Vector2 s = fixed_order_sum(space, n, KOKKOS_LAMBDA(const int i) {
    return Vector2{::cos(theta(i)), ::sin(theta(i))};
  });
  return ::sqrt(s.x * s.x + s.y * s.y) / n;
}

/// <v> = sum_j (p_j + U_j) / N: the actual velocity, carried by the flow.
template <class ExecutionSpace, class MemorySpace>
Vector2 mean_velocity(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> theta,
                      FlowField<MemorySpace> const& flow) {
  const int n = int(theta.extent(0));
  if (n == 0) return {};
  auto u = flow.u;
  auto v = flow.v;
  const Vector2 s = fixed_order_sum(space, n, KOKKOS_LAMBDA(const int i) {
    return Vector2{::cos(theta(i)) + u(i), ::sin(theta(i)) + v(i)};
  });
  return {s.x / n, s.y / n};
}

}  // namespace shoal
