#pragma once
// The rotation by the flow and the Euler-Maruyama step (MODEL.md §2), every right-hand side at
// the old state:
//   x_i     += dt (p_i + U_i)
//   theta_i += dt (V_i + Omega_i) + I_n sqrt(dt) xi_i,   Omega_i = -Im(w'_i e^{2 i theta_i})
// theta is kept wrapped to (-pi, pi], so the state and the saved frames are the same numbers.
#include <cmath>
#include <cstdint>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/random.hpp"

namespace shoal {

/// Omega_i = p_perp . G . p = -Im(w' e^{2 i theta}), from cos and sin of theta.
KOKKOS_INLINE_FUNCTION double flow_rotation(double dw_re, double dw_im, double c, double s) {
  const double cos2 = c * c - s * s;
  const double sin2 = 2.0 * c * s;
  return -(dw_im * cos2 + dw_re * sin2);
}

/// theta wrapped to (-pi, pi].
KOKKOS_INLINE_FUNCTION double wrap_angle(double theta) {
  constexpr double pi = 3.141592653589793238462643383279502884;
  constexpr double two_pi = 2.0 * pi;
  if (theta > -pi && theta <= pi) return theta;
  const double wrapped = theta - two_pi * ::floor((theta + pi) / two_pi);  // [-pi, pi)
  return wrapped == -pi ? pi : (wrapped > pi ? wrapped - two_pi : wrapped);
}

/// The noise term's source: the counter-based draw, or (for tests) draws given per swimmer.
/// The draw is keyed on the swimmer's original index id(i), not on its slot i in the spatial
/// order (Simulation), so that a fish draws the same noise however the school is sorted.
template <class MemorySpace>
struct CounterNoise {
  std::uint64_t seed;
  std::int64_t step;
  Kokkos::View<const int*, MemorySpace> id;
  KOKKOS_INLINE_FUNCTION double operator()(int i) const {
    return normal_draw(seed, step, id(i));
  }
};

template <class MemorySpace>
struct GivenNoise {
  Kokkos::View<const double*, MemorySpace> xi;
  KOKKOS_INLINE_FUNCTION double operator()(int i) const { return xi(i); }
};

template <class MemorySpace>
struct SchoolViews {
  Kokkos::View<double*, MemorySpace> x, y, theta;
};

/// One Euler-Maruyama step of every swimmer, in place.
template <class ExecutionSpace, class MemorySpace, class Noise>
void euler_maruyama_step(ExecutionSpace const& space, double dt, double I_n,
                         SchoolViews<MemorySpace> const& school,
                         Kokkos::View<const double*, MemorySpace> cos_theta,
                         Kokkos::View<const double*, MemorySpace> sin_theta,
                         Kokkos::View<const double*, MemorySpace> vision_rate,
                         FlowField<MemorySpace> const& flow, Noise const& noise) {
  const double noise_scale = I_n * ::sqrt(dt);
  auto x = school.x;
  auto y = school.y;
  auto theta = school.theta;
  auto u = flow.u;
  auto v = flow.v;
  auto dw_re = flow.dw_re;
  auto dw_im = flow.dw_im;
  Kokkos::parallel_for(
      "shoal::update::euler_maruyama", Kokkos::RangePolicy<ExecutionSpace>(space, 0, x.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        const double c = cos_theta(i), s = sin_theta(i);
        const double omega = flow_rotation(dw_re(i), dw_im(i), c, s);
        x(i) += dt * (c + u(i));
        y(i) += dt * (s + v(i));
        theta(i) = wrap_angle(theta(i) + dt * (vision_rate(i) + omega) + noise_scale * noise(i));
      });
}

/// cos and sin of every heading: computed once a step, read by the flow, vision and update.
template <class ExecutionSpace, class MemorySpace>
void headings(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> theta,
              Kokkos::View<double*, MemorySpace> cos_theta,
              Kokkos::View<double*, MemorySpace> sin_theta) {
  Kokkos::parallel_for(
      "shoal::update::headings", Kokkos::RangePolicy<ExecutionSpace>(space, 0, theta.extent(0)),
      KOKKOS_LAMBDA(const int i) {
        cos_theta(i) = ::cos(theta(i));
        sin_theta(i) = ::sin(theta(i));
      });
}

}  // namespace shoal
