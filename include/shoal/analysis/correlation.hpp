#pragma once
/// The spatial correlation of fluctuations (MODEL.md §4, the paper's Methods C):
///   C(r) = (1/C_0) sum_ij a_i . a_j delta(r - r_ij) / sum_ij delta(r - r_ij),  C(0) = 1,
/// binned in r with bins [b w, (b + 1) w) over the pairs i < j, C_0 = sum_i |a_i|^2 / N (the
/// i = j terms, so that C(0) = 1 exactly). The pair sums run as a Kokkos kernel on the default
/// execution space (kernels/correlation.hpp).
#include <vector>

namespace shoal::analysis {

/// The most bins a C(r) takes: 10^6, a school of 10^6 fish spans about 2,000 swimmer lengths, 4,000
/// bins of the default width. More come from coordinates no school has (a damaged frame).
inline constexpr double max_correlation_bins = 1e6;

struct Correlation {
  double bin_width = 0.0;
  std::vector<double> r;      // bin centres (b + 1/2) w
  std::vector<double> c;      // C(r_b); NaN where a bin holds no pair
  std::vector<double> pairs;  // pairs per bin
};

/// C(r) of the field a = (ax, ay) at positions (x, y), or of the scalar field ax when ay is empty.
/// The field is used as given: the caller subtracts the mean (a fluctuation sums to zero).
/// bins = ceil(max_r / bin_width); pairs farther apart are not counted. Throws
/// std::length_error past max_correlation_bins.
Correlation correlation_function(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& ax, const std::vector<double>& ay,
                                 double bin_width, double max_r);

/// The correlation length: the first zero crossing of C, by linear interpolation between the
/// last positive point and the first non-positive one, the curve starting at (0, 1). Empty bins
/// are skipped. NaN when C does not cross zero.
double zero_crossing(const Correlation& correlation);

/// \brief C(r) = A exp(-r / length), by least squares on ln C over the bins before the first
/// non-positive one (at least two), with the coefficient of determination of that linear fit.
struct ExponentialFit {
  double amplitude = 0.0, length = 0.0, r2 = 0.0;
  int points = 0;
};
ExponentialFit exponential_fit(const Correlation& correlation);

/// \brief y = slope x + intercept by least squares (Eigen), with R^2 = 1 - SS_res / SS_tot.
struct LinearFit {
  double slope = 0.0, intercept = 0.0, r2 = 0.0;
  int points = 0;
};
/// NaN fields when fewer than two points or all x equal.
LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace shoal::analysis
