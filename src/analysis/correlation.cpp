#include "shoal/analysis/correlation.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <Kokkos_Core.hpp>

#include "kernels/correlation.hpp"

namespace shoal::analysis {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

template <class View>
View to_device(const char* label, const std::vector<double>& values) {
  View v(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)), values.size());
  auto host = Kokkos::create_mirror_view(v);
  for (std::size_t i = 0; i < values.size(); ++i) host(i) = values[i];
  Kokkos::deep_copy(v, host);
  return v;
}

}  // namespace

Correlation correlation_function(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& ax, const std::vector<double>& ay,
                                 double bin_width, double max_r) {
  if (!(bin_width > 0.0) || !(max_r > 0.0) || !std::isfinite(max_r))
    throw std::invalid_argument("correlation_function: bin width and range must be positive");
  const std::size_t n = x.size();
  if (y.size() != n || ax.size() != n || (!ay.empty() && ay.size() != n))
    throw std::invalid_argument("correlation_function: positions and field differ in length");
  using Space = Kokkos::DefaultExecutionSpace;
  using Memory = Space::memory_space;
  using View = Kokkos::View<double*, Memory>;
  if (max_r / bin_width > max_correlation_bins)
    throw std::length_error("correlation_function: more than 10^6 bins");
  const int bins = static_cast<int>(std::ceil(max_r / bin_width));
  const int groups = correlation_groups(static_cast<int>(n));
  Kokkos::View<double**, Memory> sums("shoal::correlation::sums", groups, bins),
      counts("shoal::correlation::counts", groups, bins);
  const View dx = to_device<View>("shoal::correlation::x", x),
             dy = to_device<View>("shoal::correlation::y", y),
             dax = to_device<View>("shoal::correlation::ax", ax),
             day = to_device<View>("shoal::correlation::ay", ay);
  correlation_pair_sums<Space, Memory>(Space(), dx, dy, dax, day, bin_width, sums, counts);
  const auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sums);
  const auto k = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), counts);

  double c0 = 0;
  for (std::size_t i = 0; i < n; ++i) c0 += ax[i] * ax[i] + (ay.empty() ? 0.0 : ay[i] * ay[i]);
  c0 /= double(n);
  Correlation c;
  c.bin_width = bin_width;
  for (int b = 0; b < bins; ++b) {
    double sum = 0, pairs = 0;
    for (int g = 0; g < groups; ++g) {  // the groups in order: independent of the threads
      sum += s(g, b);
      pairs += k(g, b);
    }
    c.r.push_back((b + 0.5) * bin_width);
    c.pairs.push_back(pairs);
    c.c.push_back(pairs > 0 && c0 > 0 ? sum / pairs / c0 : nan);
  }
  return c;
}

double zero_crossing(const Correlation& correlation) {
  double r_prev = 0.0, c_prev = 1.0;
  for (std::size_t b = 0; b < correlation.c.size(); ++b) {
    const double c = correlation.c[b];
    if (std::isnan(c)) continue;
    const double r = correlation.r[b];
    if (c <= 0.0) return r_prev + (r - r_prev) * c_prev / (c_prev - c);
    r_prev = r;
    c_prev = c;
  }
  return nan;
}

CorrelationLength correlation_length(const Correlation& correlation) {
  double pairs = 0;
  for (const double k : correlation.pairs) pairs += k;
  if (pairs == 0) return {nan, "no pair of fish (fewer than two)"};
  std::size_t before = correlation.c.size();  // the last bin with C > 0 so far
  for (std::size_t b = 0; b < correlation.c.size(); ++b) {
    const double c = correlation.c[b];
    if (std::isnan(c)) continue;
    if (c > 0.0) {
      before = b;
      continue;
    }
    // C(0) = 1 holds by definition; a bin is data only as an average over enough pairs.
    if (correlation.pairs[b] < min_crossing_pairs ||
        (before < correlation.c.size() && correlation.pairs[before] < min_crossing_pairs))
      return {nan, "a bin the zero crossing is interpolated from holds fewer than 10 pairs: too "
                   "few fish for C(r) to be an average (about the mean, C is -1/(N - 1) on "
                   "average whatever the fish do; two fish have one pair, C = -1)"};
    return {zero_crossing(correlation), ""};
  }
  return {nan, "C(r) does not cross zero"};
}

ExponentialFit exponential_fit(const Correlation& correlation) {
  std::vector<double> r, log_c;
  for (std::size_t b = 0; b < correlation.c.size(); ++b) {
    const double c = correlation.c[b];
    if (std::isnan(c)) continue;
    if (c <= 0.0) break;
    r.push_back(correlation.r[b]);
    log_c.push_back(std::log(c));
  }
  const LinearFit line = linear_fit(r, log_c);
  ExponentialFit fit;
  fit.points = line.points;
  fit.amplitude = std::exp(line.intercept);
  fit.length = line.slope < 0 ? -1.0 / line.slope : nan;
  fit.r2 = line.r2;
  return fit;
}

LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y) {
  LinearFit fit;
  fit.points = static_cast<int>(x.size());
  fit.slope = fit.intercept = fit.r2 = nan;
  if (x.size() != y.size() || x.size() < 2) return fit;
  Eigen::MatrixXd design(x.size(), 2);
  Eigen::VectorXd rhs(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    design(i, 0) = x[i];
    design(i, 1) = 1.0;
    rhs(i) = y[i];
  }
  const auto qr = design.colPivHouseholderQr();
  if (qr.rank() < 2) return fit;
  const Eigen::Vector2d coefficients = qr.solve(rhs);
  fit.slope = coefficients(0);
  fit.intercept = coefficients(1);
  const double mean = rhs.mean();
  const double total = (rhs.array() - mean).square().sum();
  const double residual = (design * coefficients - rhs).squaredNorm();
  fit.r2 = total > 0 ? 1.0 - residual / total : 1.0;
  return fit;
}

}  // namespace shoal::analysis
