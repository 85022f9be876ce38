#pragma once
// The binned pair sums of the fluctuation correlation (MODEL.md §4):
//   S_b = sum_{i<j, r_ij in bin b} a_i . a_j,   n_b = #{i<j : r_ij in bin b},
// with bin b = [b w, (b+1) w), for a vector field a (dimension 2: velocity fluctuations) or a
// scalar one (dimension 1: speed fluctuations). C(r_b) = (S_b / n_b) / (sum_i |a_i|^2 / N).
//
// The rows i are dealt to a fixed number of groups (row i to group i mod G); each group sums its
// rows in order into a histogram of its own, and the groups' histograms are added in group order.
// G depends on N alone, so the sums do not depend on the number of threads.
#include <Kokkos_Core.hpp>

namespace shoal {

/// Histogram groups for N fish: enough to keep every thread of a CPU busy, few enough that their
/// histograms stay small.
inline int correlation_groups(int n) { return n < 1024 ? (n > 0 ? n : 1) : 1024; }

/// One partial histogram per group: sums(g, b) and counts(g, b), zeroed here.
template <class ExecutionSpace, class MemorySpace>
void correlation_pair_sums(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                           Kokkos::View<const double*, MemorySpace> y,
                           Kokkos::View<const double*, MemorySpace> ax,
                           Kokkos::View<const double*, MemorySpace> ay, double bin_width,
                           Kokkos::View<double**, MemorySpace> sums,
                           Kokkos::View<double**, MemorySpace> counts) {
  const int n = int(x.extent(0));
  const int groups = int(sums.extent(0));
  const int bins = int(sums.extent(1));
  const bool scalar = ay.extent(0) == 0;  // no second component: a scalar field
  const double inv_width = 1.0 / bin_width;
  const double beyond = double(bins);  // the bin of pairs past the last: not counted
  Kokkos::parallel_for(
      "shoal::correlation::pair_sums",
      // Rows near the end have few pairs: dynamic scheduling balances the groups' work.
      Kokkos::RangePolicy<ExecutionSpace, Kokkos::Schedule<Kokkos::Dynamic>>(space, 0, groups),
      KOKKOS_LAMBDA(const int g) {
        for (int b = 0; b < bins; ++b) sums(g, b) = counts(g, b) = 0.0;
        // A block of a row's pairs at a time: their bins and products first, in SIMD lanes on
        // CPUs (the square roots vectorise where math errno is off: src/CMakeLists.txt), then
        // added to the histogram one by one in j's order, so the sums are those of a plain loop.
        constexpr int block = 64;
        int bin_of[block];
        double product[block];
        for (int i = g; i < n; i += groups) {
          const double xi = x(i), yi = y(i), axi = ax(i), ayi = scalar ? 0.0 : ay(i);
          for (int j0 = i + 1; j0 < n; j0 += block) {
            const int m = n - j0 < block ? n - j0 : block;
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
            for (int t = 0; t < m; ++t) {
              const int j = j0 + t;
              const double dx = xi - x(j), dy = yi - y(j);
              const double bin = ::sqrt(dx * dx + dy * dy) * inv_width;
              bin_of[t] = int(bin < beyond ? bin : beyond);
              product[t] = axi * ax(j) + (scalar ? 0.0 : ayi * ay(j));
            }
            for (int t = 0; t < m; ++t) {
              const int b = bin_of[t];
              if (b < bins) {
                sums(g, b) += product[t];
                counts(g, b) += 1.0;
              }
            }
          }
        }
      });
}

}  // namespace shoal
