// The rotation by the flow, the Euler-Maruyama step and the counter-based noise.
#include <cmath>

#include "kernels/random.hpp"
#include "kernels/update.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

TEST(SHOAL_TEST_SUITE, update_is_one_euler_maruyama_step) {
  const int n = 257;
  const RandomSchool s = random_school(n, 3);
  std::vector<double> c, sn, rate, u, v, dwr, dwi, xi;
  for (int i = 0; i < n; ++i) {
    c.push_back(std::cos(s.theta[i]));
    sn.push_back(std::sin(s.theta[i]));
    rate.push_back(0.01 * i - 1.0);
    u.push_back(0.001 * i);
    v.push_back(-0.002 * i);
    dwr.push_back(0.3 - 0.001 * i);
    dwi.push_back(0.0005 * i);
    xi.push_back(std::sin(3.0 * i));
  }
  const double dt = 0.01, I_n = 0.5;
  SchoolViews<Memory> school{device_copy(s.x), device_copy(s.y), device_copy(s.theta)};
  FlowField<Memory> flow{device_copy(u), device_copy(v), device_copy(dwr), device_copy(dwi)};
  euler_maruyama_step<Space, Memory>(Space(), dt, I_n, school, device_copy(c), device_copy(sn),
                                     device_copy(rate), flow,
                                     GivenNoise<Memory>{device_copy(xi)});
  const auto x = host_copy(school.x), y = host_copy(school.y), th = host_copy(school.theta);
  for (int i = 0; i < n; ++i) {
    // Omega = p_perp . G . p with G = [[Re w', -Im w'], [-Im w', -Re w']]
    const double gxx = dwr[i], gxy = -dwi[i];
    const double omega = -sn[i] * (gxx * c[i] + gxy * sn[i]) + c[i] * (gxy * c[i] - gxx * sn[i]);
    const double theta = s.theta[i] + dt * (rate[i] + omega) + I_n * std::sqrt(dt) * xi[i];
    EXPECT_NEAR(x[i], s.x[i] + dt * (c[i] + u[i]), 1e-14);
    EXPECT_NEAR(y[i], s.y[i] + dt * (sn[i] + v[i]), 1e-14);
    EXPECT_NEAR(std::remainder(th[i] - theta, 2 * pi), 0.0, 1e-14);
    EXPECT_GT(th[i], -pi);
    EXPECT_LE(th[i], pi);
  }
}

TEST(SHOAL_TEST_SUITE, wrap_angle_lands_in_the_half_open_interval) {
  for (double t : {0.0, pi, -pi, 3 * pi, -3 * pi, 7.5, -7.5, 1e6, -1e6, pi - 1e-15,
                   -pi + 1e-15, 2 * pi}) {
    const double w = wrap_angle(t);
    EXPECT_GT(w, -pi) << t;
    EXPECT_LE(w, pi) << t;
    EXPECT_NEAR(std::remainder(w - t, 2 * pi), 0.0, 1e-9 * std::max(1.0, std::abs(t))) << t;
  }
  EXPECT_EQ(wrap_angle(-pi), pi);
  EXPECT_EQ(wrap_angle(1.25), 1.25);  // inside: untouched, bit for bit
}

// (Device lambdas live outside the test bodies, which CUDA's extended lambdas require.)
std::vector<double> device_draws(int n) {
  Kokkos::View<double*, Memory> draws("draws", n);
  Kokkos::parallel_for(
      "test::draws", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int i) { draws(i) = normal_draw(42, 7 + i / 64, i % 64); });
  return host_copy(draws);
}

TEST(SHOAL_TEST_SUITE, noise_is_the_same_on_this_backend_as_on_the_host) {
  const int n = 4096;
  const auto d = device_draws(n);
  int differ = 0;
  for (int i = 0; i < n; ++i) differ += d[i] != normal_draw(42, 7 + i / 64, i % 64);
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace shoal::test
