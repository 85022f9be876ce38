#pragma once
/// Statistics of a time series sampled every dt (MODEL.md §4): the mean and spread over the last
/// part of a run, its time derivative, and its dominant frequency.
#include <cstddef>
#include <vector>

namespace shoal::analysis {

/// \brief Mean and standard deviation (population, ddof = 0) of the last `fraction` of a series:
/// the last floor(fraction * n) samples.
struct WindowStatistics {
  double mean = 0.0, std = 0.0;
  std::size_t first = 0, count = 0;
};
WindowStatistics last_fraction_statistics(const std::vector<double>& values, double fraction);

/// d/dt by second-order central differences inside, one-sided first order at the two ends
/// (numpy.gradient's default). Fewer than two samples give zeros.
std::vector<double> derivative(const std::vector<double>& values, double dt);

/// \brief The strongest frequency of a series: the periodogram |X_k|^2 of the series less its mean
/// (FFTW, no window, no padding), f_k = k / (n dt) for k >= 1, over f_k <= max_frequency only
/// (the paper discards frequencies above 0.5 as individual noise). Its resolution is 1 / (n dt).
/// NaN when no f_k > 0 is allowed (n < 2, or max_frequency below 1 / (n dt)).
double dominant_frequency(const std::vector<double>& values, double dt, double max_frequency);

}  // namespace shoal::analysis
