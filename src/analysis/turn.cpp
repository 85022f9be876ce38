#include "shoal/analysis/turn.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include <Kokkos_Core.hpp>

#include "kernels/turn_delays.hpp"

namespace shoal::analysis {

std::vector<double> curvature(const std::vector<double>& x, const std::vector<double>& y,
                              double dt) {
  const std::size_t m = x.size();
  std::vector<double> k(m, 0.0);
  for (std::size_t s = 1; s + 1 < m; ++s) {
    const double vx = (x[s + 1] - x[s - 1]) / (2 * dt), vy = (y[s + 1] - y[s - 1]) / (2 * dt);
    const double ax = (x[s + 1] - 2 * x[s] + x[s - 1]) / (dt * dt),
                 ay = (y[s + 1] - 2 * y[s] + y[s - 1]) / (dt * dt);
    const double speed2 = vx * vx + vy * vy;
    k[s] = speed2 > 0 ? (vx * ay - vy * ax) / (speed2 * std::sqrt(speed2)) : 0.0;
  }
  return k;
}

namespace {

/// The delays in frames by the gemm kernel on the default execution space.
std::vector<double> turn_delays_gemm(const std::vector<double>& kappa, int n, int m, int max_lag,
                                     const std::function<void(int, int)>& after_lag) {
  using Space = Kokkos::DefaultExecutionSpace;
  using Device = Kokkos::Device<Space, Space::memory_space>;
  Kokkos::View<double**, Kokkos::LayoutLeft, Device> k("shoal::turn::kappa", n, m);
  Kokkos::View<double**, Device> tau("shoal::turn::tau", n, n);
  auto host = Kokkos::create_mirror_view(k);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < m; ++s) host(i, s) = kappa[std::size_t(i) * m + s];
  Kokkos::deep_copy(k, host);
  turn_delays<Space, Space::memory_space>(Space(), k, max_lag, tau, after_lag);
  const auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), tau);
  std::vector<double> out(std::size_t(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out[std::size_t(i) * n + j] = t(i, j);
  return out;
}

}  // namespace

std::vector<double> turn_delays_direct(const std::vector<double>& kappa, int n, int m,
                                       int max_lag) {
  const int lags = std::min(max_lag, m - 1);
  std::vector<double> tau(std::size_t(n) * n, 0.0);
  std::vector<double> x(2 * lags + 1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      for (int lag = -lags; lag <= lags; ++lag) {
        double sum = 0;
        for (int t = std::max(0, lag); t < std::min(m, m + lag); ++t)
          sum += kappa[std::size_t(i) * m + t] * kappa[std::size_t(j) * m + (t - lag)];
        x[lag + lags] = sum;
      }
      // The first maximum by increasing |lag|, positive before negative for i < j.
      int best = 0;
      for (int a = 1; a <= lags; ++a)
        for (const int lag : {i < j ? a : -a, i < j ? -a : a})
          if (x[lag + lags] > x[best + lags]) best = lag;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      const double left = best > -lags ? x[best - 1 + lags] : nan;
      const double right = best < lags ? x[best + 1 + lags] : nan;
      tau[std::size_t(i) * n + j] = best + peak_offset(left, x[best + lags], right);
    }
  return tau;
}

Turn analyse_turn(const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<double>& t, double rho, const TurnOptions& options) {
  const int m = int(t.size());
  if (m < 3) throw std::invalid_argument("analyse_turn: a turn needs at least three frames");
  const int n = int(x.size() / std::size_t(m));
  if (x.size() != std::size_t(n) * m || y.size() != x.size() || n < 1)
    throw std::invalid_argument("analyse_turn: positions are not n x m");
  const double dt = (t.back() - t.front()) / (m - 1);
  Turn turn;
  turn.kappa.resize(std::size_t(n) * m);
  for (int i = 0; i < n; ++i) {
    const auto first = std::ptrdiff_t(i) * m;
    const std::vector<double> k = curvature(std::vector<double>(x.begin() + first, x.begin() + first + m),
                                            std::vector<double>(y.begin() + first, y.begin() + first + m), dt);
    std::copy(k.begin(), k.end(), turn.kappa.begin() + first);
  }
  const int max_lag = options.max_lag < 0 ? m - 1 : options.max_lag;
  turn.tau = turn_delays_gemm(turn.kappa, n, m, max_lag, options.after_lag);
  for (double& d : turn.tau) d *= dt;

  turn.ahead_of.assign(n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) turn.ahead_of[i] += turn.tau[std::size_t(i) * n + j] < 0;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return turn.ahead_of[a] > turn.ahead_of[b]; });
  turn.rank.assign(n, 0);
  for (int r = 0; r < n; ++r) turn.rank[order[r]] = r + 1;

  // t_1: the first fish's curvature peak (in magnitude: a turn either way).
  turn.turning_time.assign(n, 0.0);
  const int first = order[0];
  int peak = 0;
  for (int s = 0; s < m; ++s)
    if (std::abs(turn.kappa[std::size_t(first) * m + s]) >
        std::abs(turn.kappa[std::size_t(first) * m + peak]))
      peak = s;
  turn.turning_time[first] = t[peak];
  for (int r = 1; r < n; ++r) {
    const int i = order[r];
    double sum = 0;
    for (int q = 0; q < r; ++q) {
      const int j = order[q];
      sum += turn.turning_time[j] + turn.tau[std::size_t(i) * n + j];
    }
    turn.turning_time[i] = sum / r;
  }

  turn.distance.resize(n);
  for (int i = 0; i < n; ++i) turn.distance[i] = std::sqrt(turn.rank[i] / rho);
  const int fitted = std::max(2, int(std::ceil(options.fit_fraction * n)));
  std::vector<double> ft, fd;
  for (int r = 0; r < std::min(fitted, n); ++r) {
    ft.push_back(turn.turning_time[order[r]]);
    fd.push_back(turn.distance[order[r]]);
  }
  turn.speed = linear_fit(ft, fd);
  return turn;
}

}  // namespace shoal::analysis
