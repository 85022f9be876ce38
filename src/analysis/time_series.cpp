#include "shoal/analysis/time_series.hpp"

#include <cmath>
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

double dominant_frequency(const std::vector<double>& values, double dt, double max_frequency) {
  const std::size_t n = values.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n < 2 || !(dt > 0.0)) return nan;
  double mean = 0;
  for (const double v : values) mean += v;
  mean /= double(n);

  // FFTW's own allocation and plan: a real-to-complex transform of n samples into n/2 + 1 bins.
  double* in = fftw_alloc_real(n);
  fftw_complex* out = fftw_alloc_complex(n / 2 + 1);
  if (in == nullptr || out == nullptr) {
    fftw_free(in);
    fftw_free(out);
    throw std::bad_alloc();
  }
  const fftw_plan plan = fftw_plan_dft_r2c_1d(int(n), in, out, FFTW_ESTIMATE);
  for (std::size_t i = 0; i < n; ++i) in[i] = values[i] - mean;
  fftw_execute(plan);
  double best = nan, best_power = -1.0;
  for (std::size_t k = 1; k <= n / 2; ++k) {
    const double f = double(k) / (double(n) * dt);
    if (f > max_frequency) break;
    const double power = out[k][0] * out[k][0] + out[k][1] * out[k][1];
    if (power > best_power) {
      best_power = power;
      best = f;
    }
  }
  fftw_destroy_plan(plan);
  fftw_free(in);
  fftw_free(out);
  return best;
}

}  // namespace shoal::analysis
