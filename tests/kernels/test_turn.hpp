// The turning-delay kernel (one gemm per lag) against the definition, one pair and one lag at a
// time, on random curvature series with and without a planted delay structure.
#include <random>

#include "kernels/turn_delays.hpp"
#include "shoal/analysis/turn.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

std::vector<double> kernel_delays(const std::vector<double>& kappa, int n, int m, int max_lag) {
  using Device = Kokkos::Device<Space, Memory>;
  Kokkos::View<double**, Kokkos::LayoutLeft, Device> k("kappa", n, m);
  Kokkos::View<double**, Device> tau("tau", n, n);
  auto h = Kokkos::create_mirror_view(k);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < m; ++s) h(i, s) = kappa[std::size_t(i) * m + s];
  Kokkos::deep_copy(k, h);
  turn_delays<Space, Memory>(Space(), k, max_lag, tau);
  const auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), tau);
  std::vector<double> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out.push_back(t(i, j));
  return out;
}

TEST(SHOAL_TEST_SUITE, turn_delays_equal_the_direct_loop) {
  std::mt19937_64 gen(2);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = 23, m = 41;
  for (const int max_lag : {0, 1, 3, 40, 100}) {
    // Noise, and a bump that fish i carries i mod 7 frames late.
    std::vector<double> kappa(std::size_t(n) * m);
    for (int i = 0; i < n; ++i)
      for (int s = 0; s < m; ++s)
        kappa[std::size_t(i) * m + s] =
            0.05 * noise(gen) + 3 * std::exp(-0.2 * std::pow(s - 15 - i % 7, 2));
    const std::vector<double> direct = analysis::turn_delays_direct(kappa, n, m, max_lag);
    const std::vector<double> kernel = kernel_delays(kappa, n, m, max_lag);
    // Both take the same maximum; the parabola's vertex differs only in rounding.
    int wrong = 0;
    for (std::size_t k = 0; k < direct.size(); ++k) wrong += std::abs(direct[k] - kernel[k]) > 1e-9;
    EXPECT_EQ(wrong, 0) << "max_lag " << max_lag;
    // Antisymmetric, and the planted delays come back (to the frame) where the lag range holds them.
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        EXPECT_EQ(kernel[std::size_t(i) * n + j], -kernel[std::size_t(j) * n + i]);
        if (max_lag >= 6) EXPECT_NEAR(kernel[std::size_t(i) * n + j], i % 7 - j % 7, 0.5);
      }
  }
}

}  // namespace
}  // namespace shoal::test
