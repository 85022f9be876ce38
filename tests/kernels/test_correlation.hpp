// The correlation pair-sum kernel against a brute-force double loop, and its independence of the
// thread count (the groups' fixed order).
#include <cmath>

#include "kernels/correlation.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

struct Histogram {
  std::vector<double> sums, counts;
};

Histogram kernel_histogram(const RandomSchool& s, const std::vector<double>& ax,
                           const std::vector<double>& ay, double width, int bins, int groups) {
  Space space;
  Kokkos::View<double**, Memory> sums("sums", groups, bins), counts("counts", groups, bins);
  correlation_pair_sums<Space, Memory>(space, device_copy(s.x), device_copy(s.y), device_copy(ax),
                                       device_copy(ay), width, sums, counts);
  const auto hs = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sums);
  const auto hc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), counts);
  Histogram h{std::vector<double>(bins, 0.0), std::vector<double>(bins, 0.0)};
  for (int g = 0; g < groups; ++g)
    for (int b = 0; b < bins; ++b) {
      h.sums[b] += hs(g, b);
      h.counts[b] += hc(g, b);
    }
  return h;
}

TEST(SHOAL_TEST_SUITE, correlation_pair_sums_match_a_double_loop) {
  const int n = 900, bins = 40;
  const double width = 0.7;
  const RandomSchool s = random_school(n, 17);
  std::vector<double> ax, ay;
  for (int i = 0; i < n; ++i) {
    ax.push_back(std::cos(s.theta[i]));
    ay.push_back(std::sin(3 * s.theta[i]));
  }
  for (const bool scalar : {false, true}) {
    const std::vector<double> second = scalar ? std::vector<double>{} : ay;
    const Histogram h = kernel_histogram(s, ax, second, width, bins, correlation_groups(n));
    std::vector<double> sums(bins, 0.0), counts(bins, 0.0);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const int b = int(std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) / width);
        if (b >= bins) continue;
        sums[b] += 0.5 * (ax[i] * ax[j] + (scalar ? 0.0 : ay[i] * ay[j]));  // each pair twice
        counts[b] += 0.5;
      }
    EXPECT_EQ(h.counts, counts) << "scalar " << scalar;
    EXPECT_LT(rel_inf_err(h.sums, sums), 1e-12) << "scalar " << scalar;
  }
}

/// The kernel's per-group sums on execution space ES.
template <class ES>
std::vector<double> group_sums(const RandomSchool& s, double width, int bins) {
  using M = typename ES::memory_space;
  const int n = int(s.x.size()), groups = correlation_groups(n);
  auto copy = [](const std::vector<double>& v) {
    Kokkos::View<double*, M> d("v", v.size());
    Kokkos::deep_copy(d, Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(
                             v.data(), v.size()));
    return d;
  };
  Kokkos::View<double**, M> sums("sums", groups, bins), counts("counts", groups, bins);
  correlation_pair_sums<ES, M>(ES(), copy(s.x), copy(s.y), copy(s.theta),
                               Kokkos::View<double*, M>("none", 0), width, sums, counts);
  const auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sums);
  return std::vector<double>(h.data(), h.data() + h.size());
}

TEST(SHOAL_TEST_SUITE, correlation_pair_sums_do_not_depend_on_the_threads) {
  // Each group sums its rows in order, so this backend (at whatever thread count ctest gives it)
  // equals Serial bit for bit; a GPU differs from the CPU in rounding only (FMA contraction).
  const RandomSchool s = random_school(1500, 5);
  const std::vector<double> here = group_sums<Space>(s, 1.3, 25),
                            serial = group_sums<Kokkos::Serial>(s, 1.3, 25);
  if (Kokkos::SpaceAccessibility<Space, Kokkos::HostSpace>::accessible) {
    EXPECT_EQ(here, serial);
  } else {
    EXPECT_LT(rel_inf_err(here, serial), 1e-12);
  }
}

}  // namespace
}  // namespace shoal::test
