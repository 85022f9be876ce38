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

/// The fewest pairs in each of the two bins that correlation_length interpolates between.
inline constexpr double min_crossing_pairs = 10;

/// \brief The correlation length xi of a C(r) of fluctuations about the group's mean, or NaN and
/// why (reason empty where xi is finite).
///
/// Fluctuations about the mean sum to zero, so the pairs' mean of C is -1 / (N - 1) whatever the
/// fish do: a few fish always give a crossing, and its place says nothing (N = 2: the one pair
/// has C = -1 and zero_crossing gives half its bin's centre, 0.375 at bins of 0.5). So xi is the
/// zero crossing only where the bins it is interpolated from (the first with C <= 0, and the last
/// before it with C > 0 if any; C(0) = 1 holds by definition) each hold at least
/// min_crossing_pairs pairs: NaN for N = 2 and 3 always, and for N up to 7 or so mostly.
struct CorrelationLength {
  double xi;
  const char* reason;  // "" where xi is finite
};
CorrelationLength correlation_length(const Correlation& correlation);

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
