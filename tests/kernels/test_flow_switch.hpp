// The flow's short-distance switch (kernels/flow_switch.hpp): an analytic school against the
// formula, the same run on every thread count and CPU backend, and the FMM against the direct sum.
#include <cmath>
#include <complex>
#include <cstring>

#include "kernels/flow_switch.hpp"
#include "kernels/update.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;
constexpr bool host_space = Kokkos::SpaceAccessibility<Space, Kokkos::HostSpace>::accessible;

/// U_i = conj(w_i), w_i = sum c_j / (z_i - z_j)^2, w'_i = -2 sum c_j / (z_i - z_j)^3 and
/// Omega_i = -Im(w'_i e^{2 i theta_i}), with std::complex: the model as written (no switch).
struct Exact {
  std::vector<double> u, v, omega;
};
Exact exact_flow(const HostState& s, double I_f) {
  Exact out;
  const std::size_t n = s.x.size();
  for (std::size_t i = 0; i < n; ++i) {
    std::complex<double> w = 0, dw = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const std::complex<double> c = I_f / pi * std::polar(1.0, s.theta[j]);
      const std::complex<double> dz(s.x[i] - s.x[j], s.y[i] - s.y[j]);
      w += c / (dz * dz);
      dw += -2.0 * c / (dz * dz * dz);
    }
    out.u.push_back(w.real());
    out.v.push_back(-w.imag());
    out.omega.push_back(-(dw * std::polar(1.0, 2.0 * s.theta[i])).imag());
  }
  return out;
}

TEST(SHOAL_TEST_SUITE, flow_switch_scales_U_and_Omega_by_the_formula) {
  // Four fish at distances exact in binary: 3 (-1/16, 0), 0 (0, 0), 1 (1/8, 0), 2 (0, 1/4).
  // Nearest neighbours: d_0 = d_3 = 1/16, d_1 = 1/8 = H (f = 1/2 exactly), d_2 = 1/4.
  HostState s;
  s.x = {0.0, 0.125, 0.0, -0.0625};
  s.y = {0.0, 0.0, 0.25, 0.0};
  s.theta = {0.3, -1.1, 2.0, 0.7};
  const double H = 0.125;
  const double d[] = {0.0625, 0.125, 0.25, 0.0625};
  ModelParameters params;
  params.flow_switch_distance = H;
  Simulation<Space> sim(Space(), params, 1, s);
  sim.compute_rates();
  const std::vector<double> u = host_copy(sim.flow().u), v = host_copy(sim.flow().v);
  const std::vector<double> dw_re = host_copy(sim.flow().dw_re);
  const std::vector<double> dw_im = host_copy(sim.flow().dw_im);
  const Exact e = exact_flow(s, params.I_f);
  for (int i = 0; i < 4; ++i) {
    const double f = 1.0 / (1.0 + std::exp(10.0 * (H - d[i]) / H));
    const double omega =
        flow_rotation(dw_re[i], dw_im[i], std::cos(s.theta[i]), std::sin(s.theta[i]));
    // Relative 1e-12: a few roundings of sums of four terms.
    const double scale = std::hypot(e.u[i], e.v[i]);
    EXPECT_NEAR(u[i], f * e.u[i], 1e-12 * scale) << "fish " << i;
    EXPECT_NEAR(v[i], f * e.v[i], 1e-12 * scale) << "fish " << i;
    EXPECT_NEAR(omega, f * e.omega[i], 1e-12 * std::abs(e.omega[i])) << "fish " << i;
  }
  EXPECT_EQ(1.0 / (1.0 + std::exp(10.0 * (H - d[1]) / H)), 0.5);
  EXPECT_EQ(flow_switch_factor(0.125, 0.125), 0.5);
  // Fish 0 at d = H/2 keeps 1 / (1 + e^5) = 0.67 % of its flow; fish 2 at 2H all but 1/(1+e^-10).
  EXPECT_NEAR(flow_switch_factor(0.0625, 0.125), 0.0066928509242848554, 1e-15);
  EXPECT_NEAR(flow_switch_factor(0.25, 0.125), 0.99995460213129761, 1e-15);

  // H = 0 is the model as written: the flow of the kernel alone.
  Simulation<Space> off(Space(), ModelParameters{}, 1, s);
  off.compute_rates();
  const std::vector<double> u0 = host_copy(off.flow().u);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(u0[i], e.u[i], 1e-12 * std::hypot(e.u[i], e.v[i]));
}

TEST(SHOAL_TEST_SUITE, flow_switch_run_is_the_same_on_every_cpu_backend_and_thread_count) {
  // ctest runs this binary at 1 and 2 OpenMP threads: each time bit for bit the Serial run.
  if (!host_space) GTEST_SKIP() << "a device backend rounds otherwise (FMA)";
  const HostState initial = disk_initial_state(200, 9);
  ModelParameters params;
  params.flow_switch_distance = 0.1;
  params.I_f = 0.05;  // a flow that the switch visibly changes within 40 steps
  Simulation<Space> sim(Space(), params, 9, initial);
  Simulation<Kokkos::Serial> serial(Kokkos::Serial(), params, 9, initial);
  ModelParameters without = params;
  without.flow_switch_distance = 0.0;
  Simulation<Space> plain(Space(), without, 9, initial);
  for (int s = 0; s < 40; ++s) {
    sim.step();
    serial.step();
    plain.step();
  }
  const HostState a = sim.state(), b = serial.state(), c = plain.state();
  const auto same = [](const std::vector<double>& p, const std::vector<double>& q) {
    return std::memcmp(p.data(), q.data(), p.size() * sizeof(double)) == 0;
  };
  EXPECT_TRUE(same(a.x, b.x));
  EXPECT_TRUE(same(a.y, b.y));
  EXPECT_TRUE(same(a.theta, b.theta));
  double moved = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    moved = std::max(moved, std::hypot(a.x[i] - c.x[i], a.y[i] - c.y[i]));
  EXPECT_GT(moved, 1e-6);  // the switch changed the run
}

TEST(SHOAL_TEST_SUITE, flow_switch_with_the_fmm_follows_the_direct_sum) {
  // The switch scales the field that either sum writes: at N = 2000 the FMM (1e-10) and the
  // direct sum agree to rounding in each fish's U and w' before the step ...
  const HostState initial = disk_initial_state(2000, 31);
  ModelParameters params;
  params.flow_switch_distance = 0.07;
  Simulation<Space> direct(Space(), params, 31, initial, FlowMethod{FlowMethod::direct});
  Simulation<Space> fmm(Space(), params, 31, initial, FlowMethod{FlowMethod::fmm});
  ASSERT_TRUE(fmm.uses_fmm());
  direct.compute_rates();
  fmm.compute_rates();
  const auto field = [](const Simulation<Space>& s) {
    return std::vector<std::vector<double>>{host_copy(s.flow().u), host_copy(s.flow().v),
                                            host_copy(s.flow().dw_re), host_copy(s.flow().dw_im)};
  };
  const auto a = field(direct), b = field(fmm);
  for (int k = 0; k < 4; ++k) {
    double diff = 0, scale = 0;
    for (std::size_t i = 0; i < a[k].size(); ++i) {
      diff = std::max(diff, std::abs(a[k][i] - b[k][i]));
      scale = std::max(scale, std::abs(a[k][i]));
    }
    EXPECT_LT(diff, 1e-10 * scale) << "component " << k;
  }
  // ... and after 50 steps within 1e-8 in every position, as without the switch.
  for (int s = 0; s < 50; ++s) {
    direct.step();
    fmm.step();
  }
  const HostState p = direct.state(), q = fmm.state();
  double worst = 0;
  for (std::size_t i = 0; i < p.x.size(); ++i)
    worst = std::max(worst, std::hypot(p.x[i] - q.x[i], p.y[i] - q.y[i]));
  EXPECT_LE(worst, 1e-8);
}

}  // namespace
}  // namespace shoal::test
