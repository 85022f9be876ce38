#include "shoal/analysis/time_series.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <fftw3.h>

namespace shoal::analysis {

WindowStatistics last_fraction_statistics(const std::vector<double>& values, double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw std::invalid_argument("last_fraction_statistics: fraction must be in (0, 1]");
  WindowStatistics s;
  const std::size_t n = values.size();
  // The last floor(fraction n) samples; the 1e-9 keeps 0.8 * 10 from rounding down to 7.
  s.count = static_cast<std::size_t>(std::floor(fraction * double(n) + 1e-9));
  s.first = n - s.count;
  if (s.count == 0) {
    s.mean = s.std = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  double sum = 0;
  for (std::size_t i = s.first; i < n; ++i) sum += values[i];
  s.mean = sum / double(s.count);
  double squares = 0;
  for (std::size_t i = s.first; i < n; ++i) squares += (values[i] - s.mean) * (values[i] - s.mean);
  s.std = std::sqrt(squares / double(s.count));
  return s;
}

std::vector<double> derivative(const std::vector<double>& values, double dt) {
  const std::size_t n = values.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  d[0] = (values[1] - values[0]) / dt;
  d[n - 1] = (values[n - 1] - values[n - 2]) / dt;
  for (std::size_t i = 1; i + 1 < n; ++i) d[i] = (values[i + 1] - values[i - 1]) / (2.0 * dt);
  return d;
}

double fisher_g_p_value(double g, std::size_t m) {
  if (!(g > 0.0) || m == 0) return std::numeric_limits<double>::quiet_NaN();
  if (g >= 1.0) return m == 1 ? 1.0 : 0.0;
  // The alternating sum's terms are about lambda^j / j! with lambda its first term, and p about
  // 1 - exp(-lambda): past lambda = 30, p is 1 to 1e-13, and the sum would cancel ruinously.
  const double lambda = double(m) * std::exp(double(m - 1) * std::log1p(-g));
  if (lambda > 30.0) return 1.0;
  long double p = 0.0L, log_binomial = 0.0L;
  const std::size_t last = std::min<std::size_t>(m, std::size_t(std::floor(1.0 / g)));
  for (std::size_t j = 1; j <= last && double(j) * g < 1.0; ++j) {
    log_binomial += std::log((long double)(m - j + 1)) - std::log((long double)j);
    const long double term =
        std::exp(log_binomial + (long double)(m - 1) * std::log1p(-(long double)j * g));
    p += (j % 2 == 1 ? term : -term);
  }
  return std::min(1.0, std::max(0.0, double(p)));
}

Spectrum dominant_frequency_of(const std::vector<double>& values, double dt, double max_frequency,
                               double alpha) {
  const std::size_t n = values.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Spectrum s{nan, nan, nan, 0, ""};
  if (!(dt > 0.0)) {
    s.reason = "no uniform frame spacing";
    return s;
  }
  // The bins searched: 1 <= k <= n/2 with k / (n dt) <= max_frequency.
  for (std::size_t k = 1; k <= n / 2 && double(k) / (double(n) * dt) <= max_frequency; ++k)
    s.bins = k;
  if (s.bins < 2) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "%zu frames %g apart resolve %zu frequenc%s up to %g: a peak needs at least "
                  "two (a span of at least %g)",
                  n, dt, s.bins, s.bins == 1 ? "y" : "ies", max_frequency, 2.0 / max_frequency);
    s.reason = text;
    return s;
  }

  // The least-squares line through (i, v_i), subtracted; then the Hann taper.
  double mean_i = 0.5 * double(n - 1), mean_v = 0.0;
  for (const double v : values) mean_v += v;
  mean_v /= double(n);
  double sii = 0.0, siv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sii += (double(i) - mean_i) * (double(i) - mean_i);
    siv += (double(i) - mean_i) * (values[i] - mean_v);
  }
  const double slope = siv / sii;
  constexpr double two_pi = 6.283185307179586476925286766559;

  // FFTW's own allocation and plan: a real-to-complex transform of n samples into n/2 + 1 bins.
  double* in = fftw_alloc_real(n);
  fftw_complex* out = fftw_alloc_complex(n / 2 + 1);
  if (in == nullptr || out == nullptr) {
    fftw_free(in);
    fftw_free(out);
    throw std::bad_alloc();
  }
  const fftw_plan plan = fftw_plan_dft_r2c_1d(int(n), in, out, FFTW_ESTIMATE);
  for (std::size_t i = 0; i < n; ++i) {
    const double window = 0.5 * (1.0 - std::cos(two_pi * double(i) / double(n)));
    in[i] = (values[i] - mean_v - slope * (double(i) - mean_i)) * window;
  }
  fftw_execute(plan);
  std::vector<double> power(s.bins + 1, 0.0);
  for (std::size_t k = 1; k <= s.bins; ++k) power[k] = out[k][0] * out[k][0] + out[k][1] * out[k][1];
  fftw_destroy_plan(plan);
  fftw_free(in);
  fftw_free(out);

  std::size_t peak = 1;
  double total = 0.0;
  for (std::size_t k = 1; k <= s.bins; ++k) {
    total += power[k];
    if (power[k] > power[peak]) peak = k;
  }
  const double resolution = 1.0 / (double(n) * dt);
  if (!(total > 0.0) || !std::isfinite(total)) {
    s.reason = total > 0.0 ? "the series is not finite" : "the series is a straight line";
    return s;
  }
  s.peak_frequency = double(peak) * resolution;
  char text[240];
  if (peak == 1) {
    std::snprintf(text, sizeof text,
                  "the power is largest at the lowest resolved frequency 1/(%zu x %g) = %.4g, one "
                  "period over the span: no shorter period is resolved",
                  n, dt, resolution);
    s.reason = text;
    return s;
  }
  s.p_value = fisher_g_p_value(power[peak] / total, s.bins);
  if (!(s.p_value < alpha)) {
    std::snprintf(text, sizeof text,
                  "the largest peak, at f = %.4g, is not significant (Fisher's g test over %zu "
                  "frequencies: p = %.3g, not below %g)",
                  s.peak_frequency, s.bins, s.p_value, alpha);
    s.reason = text;
    return s;
  }
  s.frequency = s.peak_frequency;
  return s;
}

double dominant_frequency(const std::vector<double>& values, double dt, double max_frequency) {
  return dominant_frequency_of(values, dt, max_frequency).frequency;
}

}  // namespace shoal::analysis
