#pragma once
/// Statistics of a time series sampled every dt (MODEL.md §4): the mean and spread over the last
/// part of a run, its time derivative, and its dominant frequency.
#include <cstddef>
#include <string>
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

/// \brief The dominant frequency of a series, or the reason why none is resolved.
///
/// The method: the least-squares line is subtracted (a drift is not a period), the rest is
/// tapered by a periodic Hann window w_i = (1 - cos(2 pi i / n)) / 2, and its periodogram
/// I_k = |X_k|^2 (FFTW) is taken at f_k = k / (n dt), 1 <= k <= n/2, f_k <= max_frequency (the
/// paper discards frequencies above 0.5 as individual noise). The peak is the largest I_k. It is
/// called only if
///   - it is not the lowest resolved bin k = 1 (one period over the whole span: what any drift,
///     trend or red noise gives, not a period shorter than the span), and
///   - Fisher's g test rejects white noise: g = I_peak / sum_k I_k over the m bins searched,
///     p = sum_{j=1}^{floor(1/g)} (-1)^(j-1) C(m, j) (1 - j g)^(m-1) < alpha (0.05). On the
///     tapered periodogram the test is conservative: neighbouring bins are correlated (measured
///     on white noise: 2-4.5 % of series called at alpha = 0.05, n = 11 to 1000).
/// frequency is NaN when no peak is called, and reason then says why.
struct Spectrum {
  double frequency;    // of the peak; NaN when none is called
  double peak_frequency;  // the largest bin's frequency, called or not (NaN without any bin)
  double p_value;      // Fisher's g test of the largest bin (NaN where not tested)
  std::size_t bins;    // m, the frequencies searched
  std::string reason;  // empty when a peak is called
};
inline constexpr double spectrum_alpha = 0.05;
Spectrum dominant_frequency_of(const std::vector<double>& values, double dt,
                               double max_frequency, double alpha = spectrum_alpha);

/// dominant_frequency_of(...).frequency.
double dominant_frequency(const std::vector<double>& values, double dt, double max_frequency);

/// Fisher's (1929) exact p-value of g = max I_k / sum I_k over m periodogram ordinates of
/// Gaussian white noise.
double fisher_g_p_value(double g, std::size_t m);

}  // namespace shoal::analysis
