// The dipole flow kernel against a brute-force double loop of the paper's real formula, an
// analytic two-swimmer case, and the invariants of MODEL.md §5.
#include <cmath>
#include <complex>

#include "kernels/flow.hpp"
#include "kernels/update.hpp"
#include "test_backend.hpp"

namespace shoal::test {
namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

struct HostFlow {
  std::vector<double> u, v, dw_re, dw_im, omega;
};

/// Which direct-sum kernel: the backend's choice, or one of the two explicitly, with a tile size.
struct Kernel {
  enum { chosen, flat, tiled } method = chosen;
  int tile = 128;
};

HostFlow kernel_flow(const RandomSchool& s, double I_f, Kernel kernel = {}) {
  const std::size_t n = s.x.size();
  std::vector<double> c(n), sn(n);
  for (std::size_t i = 0; i < n; ++i) {
    c[i] = std::cos(s.theta[i]);
    sn[i] = std::sin(s.theta[i]);
  }
  auto x = device_copy(s.x), y = device_copy(s.y), cs = device_copy(c), ss = device_copy(sn);
  DeviceView c_re("c_re", n), c_im("c_im", n);
  FlowField<Memory> flow(n);
  Space space;
  dipole_strengths<Space, Memory>(space, I_f, cs, ss, c_re, c_im);
  switch (kernel.method) {
    case Kernel::chosen: direct_flow<Space, Memory>(space, x, y, c_re, c_im, flow); break;
    case Kernel::flat: direct_flow_flat<Space, Memory>(space, x, y, c_re, c_im, flow); break;
    case Kernel::tiled:
      direct_flow_tiled<Space, Memory>(space, x, y, c_re, c_im, flow, kernel.tile);
      break;
  }
  space.fence();
  HostFlow out{host_copy(flow.u), host_copy(flow.v), host_copy(flow.dw_re), host_copy(flow.dw_im),
               {}};
  for (std::size_t i = 0; i < n; ++i) {
    out.omega.push_back(flow_rotation(out.dw_re[i], out.dw_im[i], c[i], sn[i]));
  }
  return out;
}

/// The paper's real form U_i = sum (I_f/pi)(p_j_perp sin 2a + p_j cos 2a) / r^2,
/// a = angle(x_i - x_j) - theta_j, and the gradient from the complex form with std::complex.
HostFlow brute_force_flow(const RandomSchool& s, double I_f) {
  const std::size_t n = s.x.size();
  HostFlow out;
  for (std::size_t i = 0; i < n; ++i) {
    double u = 0, v = 0;
    std::complex<double> dw = 0;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      const double r2 = dx * dx + dy * dy;
      const double a = std::atan2(dy, dx) - s.theta[j];
      const double pjx = std::cos(s.theta[j]), pjy = std::sin(s.theta[j]);
      u += I_f / pi * (-pjy * std::sin(2 * a) + pjx * std::cos(2 * a)) / r2;
      v += I_f / pi * (pjx * std::sin(2 * a) + pjy * std::cos(2 * a)) / r2;
      const std::complex<double> dz(dx, dy);
      dw += -2.0 * (I_f / pi) * std::polar(1.0, s.theta[j]) / (dz * dz * dz);
    }
    out.u.push_back(u);
    out.v.push_back(v);
    out.dw_re.push_back(dw.real());
    out.dw_im.push_back(dw.imag());
    // Omega = p_perp . G . p with G from its definition (G_xx = Re w', G_xy = G_yx = -Im w')
    const double gxx = dw.real(), gxy = -dw.imag(), gyy = -dw.real();
    const double c = std::cos(s.theta[i]), sn = std::sin(s.theta[i]);
    out.omega.push_back(-sn * (gxx * c + gxy * sn) + c * (gxy * c + gyy * sn));
  }
  return out;
}

TEST(SHOAL_TEST_SUITE, flow_matches_brute_force_on_random_schools) {
  for (const auto method : {Kernel::chosen, Kernel::flat, Kernel::tiled}) {
    for (const int n : {2, 17, 1000, 3000}) {
      const RandomSchool s = random_school(n, 11 + n);
      const HostFlow k = kernel_flow(s, 0.01, {method}), b = brute_force_flow(s, 0.01);
      // Round-off of an N-term sum of terms up to ~1/r_min^2: 1e-11 of the largest value.
      EXPECT_LT(rel_inf_err(k.u, b.u), 1e-11) << "N = " << n << ", kernel " << method;
      EXPECT_LT(rel_inf_err(k.v, b.v), 1e-11) << "N = " << n << ", kernel " << method;
      EXPECT_LT(rel_inf_err(k.dw_re, b.dw_re), 1e-11) << "N = " << n << ", kernel " << method;
      EXPECT_LT(rel_inf_err(k.dw_im, b.dw_im), 1e-11) << "N = " << n << ", kernel " << method;
      EXPECT_LT(rel_inf_err(k.omega, b.omega), 1e-11) << "N = " << n << ", kernel " << method;
    }
  }
}

TEST(SHOAL_TEST_SUITE, tiled_flow_equals_flat_flow_for_any_tile) {
  // The two kernels add the same terms; only the order of the flat kernel's SIMD lanes differs,
  // so they agree to a few ulps of the largest term's sum. Sizes straddle the tile boundaries.
  for (const int tile : {1, 7, 128}) {
    for (const int n : {1, 2, 127, 128, 129, 700}) {
      const RandomSchool s = random_school(n, 3 * n + tile);
      const HostFlow f = kernel_flow(s, 0.02, {Kernel::flat}),
                     t = kernel_flow(s, 0.02, {Kernel::tiled, tile});
      EXPECT_LE(rel_inf_err(t.u, f.u), 1e-13) << "N = " << n << ", tile " << tile;
      EXPECT_LE(rel_inf_err(t.v, f.v), 1e-13) << "N = " << n << ", tile " << tile;
      EXPECT_LE(rel_inf_err(t.dw_re, f.dw_re), 1e-13) << "N = " << n << ", tile " << tile;
      EXPECT_LE(rel_inf_err(t.dw_im, f.dw_im), 1e-13) << "N = " << n << ", tile " << tile;
    }
  }
}

TEST(SHOAL_TEST_SUITE, flow_of_one_dipole_is_analytic) {
  // Swimmer 1 at distance r along the x axis from swimmer 0 (heading theta0): there
  // w = c0 / r^2, so U = (I_f/pi) (cos theta0, -sin theta0) / r^2 and w' = -2 c0 / r^3.
  const double r = 1.7, theta0 = 0.3, I_f = 0.05;
  RandomSchool s{{0.0, r}, {0.0, 0.0}, {theta0, -2.0}};
  const HostFlow k = kernel_flow(s, I_f);
  const double scale = I_f / pi;
  EXPECT_NEAR(k.u[1], scale * std::cos(theta0) / (r * r), 1e-16);
  EXPECT_NEAR(k.v[1], -scale * std::sin(theta0) / (r * r), 1e-16);
  EXPECT_NEAR(k.dw_re[1], -2 * scale * std::cos(theta0) / (r * r * r), 1e-16);
  EXPECT_NEAR(k.dw_im[1], -2 * scale * std::sin(theta0) / (r * r * r), 1e-16);
}

TEST(SHOAL_TEST_SUITE, flow_is_exactly_zero_without_dipoles) {
  const RandomSchool s = random_school(500, 5);
  const HostFlow k = kernel_flow(s, 0.0);
  int nonzero = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    nonzero += k.u[i] != 0 || k.v[i] != 0 || k.dw_re[i] != 0 || k.dw_im[i] != 0 ||
               k.omega[i] != 0;
  }
  EXPECT_EQ(nonzero, 0);
}

TEST(SHOAL_TEST_SUITE, flow_rotates_with_the_school_and_omega_is_invariant) {
  const RandomSchool s = random_school(800, 21);
  const double alpha = 0.7, shift_x = 12.5, shift_y = -3.25;
  RandomSchool moved = s;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    moved.x[i] = std::cos(alpha) * s.x[i] - std::sin(alpha) * s.y[i] + shift_x;
    moved.y[i] = std::sin(alpha) * s.x[i] + std::cos(alpha) * s.y[i] + shift_y;
    moved.theta[i] = s.theta[i] + alpha;
  }
  const HostFlow a = kernel_flow(s, 0.01), b = kernel_flow(moved, 0.01);
  std::vector<double> u_rot, v_rot;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    u_rot.push_back(std::cos(alpha) * a.u[i] - std::sin(alpha) * a.v[i]);
    v_rot.push_back(std::sin(alpha) * a.u[i] + std::cos(alpha) * a.v[i]);
  }
  // Translation changes the positions' round-off: 1e-10 of the largest value.
  EXPECT_LT(rel_inf_err(b.u, u_rot), 1e-10);
  EXPECT_LT(rel_inf_err(b.v, v_rot), 1e-10);
  EXPECT_LT(rel_inf_err(b.omega, a.omega), 1e-10);
}

}  // namespace
}  // namespace shoal::test
