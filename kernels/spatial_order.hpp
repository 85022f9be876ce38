#pragma once
// The spatial order (Simulation): the swimmers' Morton order and the arrays gathered into it.
// Free functions rather than lambdas in the Simulation's members: nvcc takes no device lambda in
// a constructor or a private member function.
#include <cstddef>
#include <cstdint>

#include <Kokkos_Core.hpp>

#include "kernels/fmm_tree.hpp"

namespace shoal {

/// v(i) = i.
template <class ExecutionSpace, class MemorySpace>
void fill_identity(ExecutionSpace const& space, Kokkos::View<int*, MemorySpace> v) {
  Kokkos::parallel_for(
      "shoal::spatial_order::identity",
      Kokkos::RangePolicy<ExecutionSpace>(space, 0, v.extent(0)),
      KOKKOS_LAMBDA(const int i) { v(i) = i; });
}

/// out(k) = in(from(k)).
template <class ExecutionSpace, class T, class MemorySpace>
void gather(ExecutionSpace const& space, Kokkos::View<const int*, MemorySpace> from,
            Kokkos::View<const T*, MemorySpace> in, Kokkos::View<T*, MemorySpace> out) {
  Kokkos::parallel_for(
      "shoal::spatial_order::gather",
      Kokkos::RangePolicy<ExecutionSpace>(space, 0, out.extent(0)),
      KOKKOS_LAMBDA(const int k) { out(k) = in(from(k)); });
}

/// from(k): the slot whose swimmer goes to slot k in the Morton order of (x, y) on a grid of
/// 2^16 cells an axis over their bounding square (cells far smaller than a neighbourhood's share
/// of the cache at 10^6 fish, and four radix passes). Ties keep the current order: the radix
/// sort is stable and independent of the thread count, so the order is the same on every backend.
/// False, and from untouched, where the school has no extent (fewer than two distinct points).
template <class ExecutionSpace, class MemorySpace>
bool morton_order(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                  Kokkos::View<const double*, MemorySpace> y,
                  Kokkos::View<int*, MemorySpace> from) {
  const int n = int(x.extent(0));
  const auto bx = fmm_bounds(space, x), by = fmm_bounds(space, y);
  const double size = bx.max_val - bx.min_val > by.max_val - by.min_val
                          ? bx.max_val - bx.min_val
                          : by.max_val - by.min_val;
  if (n < 2 || !(size > 0) || !(size < 1e308)) return false;  // NaN: compute_rates throws
  constexpr int bits = 16;
  const double to_grid = double(1 << bits) / size;
  const std::uint64_t top = (std::uint64_t(1) << bits) - 1;
  const double lo_x = bx.min_val, lo_y = by.min_val;
  Kokkos::View<std::uint64_t*, MemorySpace> codes("shoal::spatial_order::codes", n),
      codes_tmp("shoal::spatial_order::codes_tmp", n);
  Kokkos::View<int*, MemorySpace> from_tmp("shoal::spatial_order::from_tmp", n),
      histogram("shoal::spatial_order::histogram",
                256 * std::size_t((n + radix_sort_chunk - 1) / radix_sort_chunk));
  Kokkos::parallel_for(
      "shoal::spatial_order::morton", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i) {
        codes(i) = morton_code((x(i) - lo_x) * to_grid, (y(i) - lo_y) * to_grid, top);
        from(i) = i;
      });
  // radix_sort_pairs swaps its buffers: the result lands in whichever `from` names at the end.
  Kokkos::View<int*, MemorySpace> sorted = from;
  radix_sort_pairs<ExecutionSpace, MemorySpace>(space, n, 2 * bits, codes, sorted, codes_tmp,
                                                from_tmp, histogram);
  if (sorted.data() != from.data()) Kokkos::deep_copy(space, from, sorted);
  return true;
}

}  // namespace shoal
