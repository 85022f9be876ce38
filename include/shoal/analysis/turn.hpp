#pragma once
/// Information transfer in a turn (MODEL.md §4, after Attanasi et al. 2014, the paper's Methods C):
/// the curvature of each trajectory, the mutual delays that maximise the cross-correlation of
/// curvatures, the ranks, the absolute turning times, the order and distance d_i = sqrt(o_i / rho),
/// and the information speed c = the slope of d against t.
#include <functional>
#include <vector>

#include "shoal/analysis/correlation.hpp"

namespace shoal::analysis {

/// kappa(t) = (x' y'' - y' x'') / (x'^2 + y'^2)^(3/2) of one trajectory sampled every dt, with
/// second-order central differences; the two end samples get 0 (no centred difference there).
std::vector<double> curvature(const std::vector<double>& x, const std::vector<double>& y,
                              double dt);

struct TurnOptions {
  int max_lag = -1;           // frames; -1: the window's length less one (every lag)
  double fit_fraction = 1.0;  // fit c over the first ceil(fraction n) ranks (the linear regime)
  // Called after each lag's product (done of total): progress, and a way to stop (by throwing).
  std::function<void(int done, int total)> after_lag;
};

/// \brief The turn of n fish over m frames: positions x, y as n x m row-major (fish i's frame k at
/// i m + k), frame times t, and the group's density rho (fish per unit area).
struct Turn {
  std::vector<double> kappa;   // n x m, the curvatures
  std::vector<double> tau;     // n x n, tau_ij in time units (< 0: i turns ahead of j)
  std::vector<int> ahead_of;   // per fish: how many fish it turns ahead of
  std::vector<int> rank;       // 1 = ahead of the most fish (ties: the smaller index first)
  std::vector<double> turning_time;  // t_1 = its curvature's peak; t_i = mean_{rank_j<rank_i} (t_j + tau_ij)
  std::vector<double> distance;      // d_i = sqrt(o_i / rho), o_i = rank_i
  LinearFit speed;                   // d = c t + d_0 over the fitted ranks: c = speed.slope
};

Turn analyse_turn(const std::vector<double>& x, const std::vector<double>& y,
                  const std::vector<double>& t, double rho, const TurnOptions& options);

/// tau_ij by the definition, one pair and one lag at a time (for the tests and small sets).
std::vector<double> turn_delays_direct(const std::vector<double>& kappa, int n, int m, int max_lag);

}  // namespace shoal::analysis
