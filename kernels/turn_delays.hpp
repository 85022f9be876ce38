#pragma once
// The mutual turning delays of a turn (MODEL.md §4, the paper's eq. time_delay):
//   tau_ij = argmax_tau X_ij(tau),   X_ij(tau) = sum_t kappa_i(t) kappa_j(t - tau),
// over the lags |tau| <= max_lag frames, the sum over the frames where both factors exist.
// For each lag tau >= 0 the whole matrix X(tau) = K[:, tau:] K[:, :m - tau]^T is one matrix
// product (Kokkos Kernels' gemm); X(-tau) = X(tau)^T. The peak is refined to a fraction of a
// frame by the parabola through it and its two neighbours. tau_ij < 0: i turns ahead of j.
#include <functional>
#include <limits>
#include <string>

#include <KokkosBlas3_gemm.hpp>
#include <Kokkos_Core.hpp>

namespace shoal {

/// The parabola's vertex offset through (-1, a), (0, b), (1, c) about a maximum b, in [-1/2, 1/2];
/// 0 where a neighbour is missing (NaN: the lag range's edge) or the three are collinear.
KOKKOS_INLINE_FUNCTION double peak_offset(double a, double b, double c) {
  const double curvature = a - 2.0 * b + c;
  if (!(curvature < 0.0)) return 0.0;  // NaN or not a strict maximum
  const double offset = 0.5 * (a - c) / curvature;
  return offset < -0.5 ? -0.5 : offset > 0.5 ? 0.5 : offset;
}

/// kappa: n fish x m frames. tau: n x n, filled with the delays in frames (antisymmetric, zero
/// on the diagonal). Ties between lags go to the smaller |lag|; between +k and -k to the sign
/// that keeps tau antisymmetric (positive for i < j).
template <class ExecutionSpace, class MemorySpace>
void turn_delays(ExecutionSpace const& space,
                 Kokkos::View<const double**, Kokkos::LayoutLeft,
                              Kokkos::Device<ExecutionSpace, MemorySpace>>
                     kappa,
                 int max_lag, Kokkos::View<double**, Kokkos::Device<ExecutionSpace, MemorySpace>> tau,
                 const std::function<void(int done, int total)>& after_lag = {}) {
  using Matrix = Kokkos::View<double**, Kokkos::LayoutLeft, Kokkos::Device<ExecutionSpace, MemorySpace>>;
  using Lags = Kokkos::View<int**, Kokkos::Device<ExecutionSpace, MemorySpace>>;
  const int n = int(kappa.extent(0)), m = int(kappa.extent(1));
  const int lags = max_lag < m - 1 ? max_lag : m - 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto alloc = [&](const char* label) {
    return Matrix(Kokkos::view_alloc(space, Kokkos::WithoutInitializing, std::string(label)), n, n);
  };
  // Per ordered pair, over the lags tau >= 0: the best value, its lag, the values one lag before
  // and after it, the previous lag's value, and X(1) (the neighbour of lag 0 on the other side).
  Matrix x = alloc("shoal::turn::x"), best = alloc("shoal::turn::best"),
         before = alloc("shoal::turn::before"), after = alloc("shoal::turn::after"),
         previous = alloc("shoal::turn::previous"), lag_one = alloc("shoal::turn::lag_one");
  Lags best_lag(Kokkos::view_alloc(space, Kokkos::WithoutInitializing, "shoal::turn::best_lag"), n, n);
  const auto pairs = Kokkos::MDRangePolicy<ExecutionSpace, Kokkos::Rank<2>>(space, {0, 0}, {n, n});

  for (int lag = 0; lag <= lags; ++lag) {
    const auto later = Kokkos::subview(kappa, Kokkos::ALL, Kokkos::make_pair(lag, m));
    const auto earlier = Kokkos::subview(kappa, Kokkos::ALL, Kokkos::make_pair(0, m - lag));
    space.fence();
    KokkosBlas::gemm("N", "T", 1.0, later, earlier, 0.0, x);
    Kokkos::fence();
    Kokkos::parallel_for(
        "shoal::turn::track_peak", pairs, KOKKOS_LAMBDA(const int i, const int j) {
          const double v = x(i, j);
          if (lag == 0) {
            best(i, j) = v;
            best_lag(i, j) = 0;
            before(i, j) = after(i, j) = lag_one(i, j) = nan;
          } else {
            if (lag == 1) lag_one(i, j) = v;
            if (lag == best_lag(i, j) + 1) after(i, j) = v;
            if (v > best(i, j)) {
              best(i, j) = v;
              best_lag(i, j) = lag;
              before(i, j) = previous(i, j);
              after(i, j) = nan;
            }
          }
          previous(i, j) = v;
        });
    // The host hears of each lag done (a progress display; it may throw to stop the work).
    if (after_lag) {
      space.fence();
      after_lag(lag + 1, lags + 1);
    }
  }
  // Each ordered pair's best over tau >= 0 against its transpose's (the lags tau <= 0).
  Kokkos::parallel_for(
      "shoal::turn::delays", pairs, KOKKOS_LAMBDA(const int i, const int j) {
        if (i == j) {
          tau(i, j) = 0.0;
          return;
        }
        const int forward = best_lag(i, j), backward = best_lag(j, i);
        const double f = best(i, j), b = best(j, i);
        const bool take_forward =
            f > b || (f == b && (forward < backward || (forward == backward && i < j)));
        if (take_forward) {
          const double left = forward > 0 ? before(i, j) : lag_one(j, i);
          tau(i, j) = forward + peak_offset(left, f, after(i, j));
        } else {
          const double right = backward > 0 ? before(j, i) : lag_one(i, j);
          tau(i, j) = -(backward + peak_offset(right, b, after(j, i)));
        }
      });
}

}  // namespace shoal
