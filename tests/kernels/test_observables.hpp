// Polarization and mean velocity on hand-made schools, and the fixed-order sum.
#include <cmath>

#include "kernels/observables.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

double polarization_of(const std::vector<double>& theta) {
  return polarization<Space, Memory>(Space(), device_copy(theta));
}

TEST(SHOAL_TEST_SUITE, polarization_of_hand_made_schools) {
  // 5000 equal terms: the sum's round-off is at most ~N eps.
  EXPECT_NEAR(polarization_of(std::vector<double>(5000, 0.4)), 1.0, 5000 * 2.3e-16);
  // Pairs heading opposite ways cancel.
  std::vector<double> opposite;
  for (int i = 0; i < 3001; ++i) opposite.push_back(i % 2 ? 0.3 : 0.3 - pi);
  opposite.back() = 1.0;  // one unpaired swimmer: P = 1/N
  EXPECT_NEAR(polarization_of(opposite), 1.0 / 3001, 1e-13);
  // Three headings 120 degrees apart: P = 0.
  EXPECT_NEAR(polarization_of({0.0, 2 * pi / 3, -2 * pi / 3}), 0.0, 1e-15);
}

TEST(SHOAL_TEST_SUITE, mean_velocity_adds_the_flow) {
  const int n = 4099;  // more than one block, not a multiple of it
  std::vector<double> theta(n, pi / 2), u(n), v(n), zero(n, 0.0);
  long double su = 0, sv = 0;
  for (int i = 0; i < n; ++i) {
    u[i] = 0.01 * std::sin(i);
    v[i] = 0.02 * std::cos(i);
    su += u[i];
    sv += v[i];
  }
  FlowField<Memory> flow{device_copy(u), device_copy(v), device_copy(zero), device_copy(zero)};
  const Vector2 m = mean_velocity<Space, Memory>(Space(), device_copy(theta), flow);
  EXPECT_NEAR(m.x, std::cos(pi / 2) + double(su / n), 1e-15);
  EXPECT_NEAR(m.y, 1.0 + double(sv / n), 1e-15);
}

// (Device lambdas live outside the test bodies, which CUDA's extended lambdas require.)
Vector2 sum_plus_minus(const DeviceView& view) {
  return fixed_order_sum(Space(), int(view.extent(0)), KOKKOS_LAMBDA(const int i) {
    return Vector2{view(i), -view(i)};
  });
}

TEST(SHOAL_TEST_SUITE, fixed_order_sum_is_the_blocked_serial_sum) {
  const int n = 10007;
  std::vector<double> values(n);
  for (int i = 0; i < n; ++i) values[i] = std::sin(1.0 + i) * std::exp(double(i % 37));
  const Vector2 s = sum_plus_minus(device_copy(values));
  double expected = 0;  // 2048-blocks in order, each in order: the same rounding
  for (int b = 0; b * 2048 < n; ++b) {
    double block = 0;
    for (int i = b * 2048; i < std::min(n, (b + 1) * 2048); ++i) block += values[i];
    expected += block;
  }
  EXPECT_EQ(s.x, expected);
  EXPECT_EQ(s.y, -expected);
}

}  // namespace
}  // namespace shoal::test
