#pragma once
// The dipole flow and its gradient (MODEL.md §2): with complex positions z and strengths
// c_j = (I_f / pi) e^{i theta_j},
//   w_i  = u_i - i v_i = sum_{j != i} c_j / (z_i - z_j)^2
//   w'_i =          -2   sum_{j != i} c_j / (z_i - z_j)^3
// Every later flow method (an FMM) fills the same FlowField, so the rest of a step does not
// know which method made it.
#include <Kokkos_Core.hpp>

namespace shoal {

/// \brief The flow at every swimmer: velocity U = (u, v) and w' = dw/dz, from which the velocity
/// gradient follows (G_xx = Re w', G_xy = G_yx = -Im w', G_yy = -Re w').
template <class MemorySpace>
struct FlowField {
  Kokkos::View<double*, MemorySpace> u, v, dw_re, dw_im;

  FlowField() = default;
  FlowField(Kokkos::View<double*, MemorySpace> u_, Kokkos::View<double*, MemorySpace> v_,
            Kokkos::View<double*, MemorySpace> dw_re_, Kokkos::View<double*, MemorySpace> dw_im_)
      : u(u_), v(v_), dw_re(dw_re_), dw_im(dw_im_) {}
  explicit FlowField(std::size_t n)
      : u(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::flow::u"), n),
        v(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::flow::v"), n),
        dw_re(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::flow::dw_re"), n),
        dw_im(Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::flow::dw_im"), n) {}
};

/// One source's term given inv_r2 = 1 / |d|^2 (0 for d = 0): c q^2 into (w_re, w_im) and
/// c q^3 into (w3_re, w3_im), q = 1 / (z_i - z_j).
KOKKOS_FORCEINLINE_FUNCTION void accumulate_dipole_term(double dx, double dy, double inv_r2,
                                                        double c_re, double c_im, double& w_re,
                                                        double& w_im, double& w3_re,
                                                        double& w3_im) {
  // q = 1 / (z_i - z_j) = conj(d) / |d|^2
  const double q_re = dx * inv_r2;
  const double q_im = -dy * inv_r2;
  const double q2_re = q_re * q_re - q_im * q_im;
  const double q2_im = 2.0 * q_re * q_im;
  // t = c q^2 (the term of w); t q is the term of w' / (-2)
  const double t_re = c_re * q2_re - c_im * q2_im;
  const double t_im = c_re * q2_im + c_im * q2_re;
  w_re += t_re;
  w_im += t_im;
  w3_re += t_re * q_re - t_im * q_im;
  w3_im += t_re * q_im + t_im * q_re;
}

/// The sum of one source j's contribution to w and to w'/(-2) at a target, accumulated into
/// (w_re, w_im) and (w3_re, w3_im). One division, no transcendental function.
/// A source at the target itself (r^2 = 0: the self term) contributes nothing.
KOKKOS_FORCEINLINE_FUNCTION void accumulate_dipole(double dx, double dy, double c_re, double c_im,
                                                   double& w_re, double& w_im, double& w3_re,
                                                   double& w3_im) {
  const double r2 = dx * dx + dy * dy;
  // No condition here: GCC (under its default -ftrapping-math) vectorises no loop with one, so
  // `r2 > 0 ? 1 / r2 : 0` ran the sums scalar, 10x slower. Adding the smallest normal double
  // leaves every r2 >= 2^-968 unchanged (it is below half an ulp), so 1 / r2 is exact as before,
  // and at r2 = 0 it keeps 1 / r2 finite, so that dx = dy = 0 make q = 0.
  accumulate_dipole_term(dx, dy, 1.0 / (r2 + 0x1p-1022), c_re, c_im, w_re, w_im, w3_re, w3_im);
}

/// accumulate_dipole for the FMM's near field (P2P), where the SIMD lanes are 8 of a target's
/// sources: the same terms, and a self pair or two coincident fish (r^2 = 0) again contribute
/// nothing, by a 0/1 factor (no conditional division, so it vectorises without AVX-512's masks
/// too). In the near field's former lanes of 8 targets the `r2 + 2^-1022` of accumulate_dipole
/// made GCC 12 (AVX-512) split them into two 4-wide halves and spill the sums: the FMM 1.25x
/// slower. The two agree for every r2 >= 2^-968.
KOKKOS_FORCEINLINE_FUNCTION void accumulate_dipole_near(double dx, double dy, double c_re,
                                                        double c_im, double& w_re, double& w_im,
                                                        double& w3_re, double& w3_im) {
  const double r2 = dx * dx + dy * dy;
  const double keep = r2 > 0 ? 1.0 : 0.0;
  accumulate_dipole_term(dx, dy, keep / (r2 + (1.0 - keep)), c_re, c_im, w_re, w_im, w3_re, w3_im);
}

/// Direct all-pairs sum, flat: one thread per target streams over all sources, vectorised on
/// CPUs. Each target sums its sources in index order (in SIMD lanes on CPUs), so the result does
/// not depend on the number of threads. c_re, c_im are the dipole strengths (dipole_strengths).
template <class ExecutionSpace, class MemorySpace>
void direct_flow_flat(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                      Kokkos::View<const double*, MemorySpace> y,
                      Kokkos::View<const double*, MemorySpace> c_re,
                      Kokkos::View<const double*, MemorySpace> c_im,
                      FlowField<MemorySpace> const& out) {
  const int n = int(x.extent(0));
  auto u = out.u;
  auto v = out.v;
  auto dw_re = out.dw_re;
  auto dw_im = out.dw_im;
  Kokkos::parallel_for(
      "shoal::flow::direct_flat", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i) {
        const double xi = x(i);
        const double yi = y(i);
        double w_re = 0.0, w_im = 0.0, w3_re = 0.0, w3_im = 0.0;
        const double* KOKKOS_RESTRICT xs = x.data();
        const double* KOKKOS_RESTRICT ys = y.data();
        const double* KOKKOS_RESTRICT cr = c_re.data();
        const double* KOKKOS_RESTRICT ci = c_im.data();
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd reduction(+ : w_re, w_im, w3_re, w3_im)
#endif
        for (int j = 0; j < n; ++j) {
          accumulate_dipole(xi - xs[j], yi - ys[j], cr[j], ci[j], w_re, w_im, w3_re, w3_im);
        }
        u(i) = w_re;
        v(i) = -w_im;
        dw_re(i) = -2.0 * w3_re;
        dw_im(i) = -2.0 * w3_im;
      });
}

/// Direct all-pairs sum, tiled for GPUs: a team owns `tile` targets; the sources pass through
/// team scratch memory one tile at a time, so each source is read from global memory once per
/// team rather than once per target. Each target still sums its sources in index order, one
/// thread per target, so the result does not depend on the team size.
template <class ExecutionSpace, class MemorySpace>
struct TiledFlow {
  using Policy = Kokkos::TeamPolicy<ExecutionSpace>;
  using Member = typename Policy::member_type;
  using Scratch = Kokkos::View<double*, typename ExecutionSpace::scratch_memory_space,
                               Kokkos::MemoryTraits<Kokkos::Unmanaged>>;
  static constexpr int scratch_arrays = 8;  // a source tile (x, y, c) and the targets' sums

  Kokkos::View<const double*, MemorySpace> x, y, c_re, c_im;
  FlowField<MemorySpace> out;
  int n, tile;

  static std::size_t scratch_bytes(int tile) { return scratch_arrays * Scratch::shmem_size(tile); }

  KOKKOS_FUNCTION void operator()(const Member& team) const {
    const auto& scratch = team.team_scratch(0);
    Scratch sx(scratch, tile), sy(scratch, tile), scr(scratch, tile), sci(scratch, tile);
    Scratch w_re(scratch, tile), w_im(scratch, tile), w3_re(scratch, tile), w3_im(scratch, tile);
    const int first = team.league_rank() * tile;
    const int targets = first + tile <= n ? tile : n - first;
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, targets), [&](const int t) {
      w_re(t) = w_im(t) = w3_re(t) = w3_im(t) = 0.0;
    });
    for (int start = 0; start < n; start += tile) {
      const int sources = start + tile <= n ? tile : n - start;
      team.team_barrier();  // the previous tile is no longer read
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, sources), [&](const int s) {
        sx(s) = x(start + s);
        sy(s) = y(start + s);
        scr(s) = c_re(start + s);
        sci(s) = c_im(start + s);
      });
      team.team_barrier();
      Kokkos::parallel_for(Kokkos::TeamThreadRange(team, targets), [&](const int t) {
        const double xi = x(first + t), yi = y(first + t);
        double a = w_re(t), b = w_im(t), c = w3_re(t), d = w3_im(t);
        for (int s = 0; s < sources; ++s) {
          accumulate_dipole(xi - sx(s), yi - sy(s), scr(s), sci(s), a, b, c, d);
        }
        w_re(t) = a;
        w_im(t) = b;
        w3_re(t) = c;
        w3_im(t) = d;
      });
    }
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, targets), [&](const int t) {
      out.u(first + t) = w_re(t);
      out.v(first + t) = -w_im(t);
      out.dw_re(first + t) = -2.0 * w3_re(t);
      out.dw_im(first + t) = -2.0 * w3_im(t);
    });
  }
};

template <class ExecutionSpace, class MemorySpace>
void direct_flow_tiled(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                       Kokkos::View<const double*, MemorySpace> y,
                       Kokkos::View<const double*, MemorySpace> c_re,
                       Kokkos::View<const double*, MemorySpace> c_im,
                       FlowField<MemorySpace> const& out, int tile = 128) {
  using Functor = TiledFlow<ExecutionSpace, MemorySpace>;
  const int n = int(x.extent(0));
  if (n == 0) return;
  const Functor functor{x, y, c_re, c_im, out, n, tile};
  const int league = (n + tile - 1) / tile;
  const auto bytes = Kokkos::PerTeam(Functor::scratch_bytes(tile));
  // One thread per target where the backend allows it (GPUs); fewer threads loop (CPUs).
  const int team_size_max = typename Functor::Policy(space, league, 1)
                                .set_scratch_size(0, bytes)
                                .team_size_max(functor, Kokkos::ParallelForTag());
  const int team_size = tile < team_size_max ? tile : team_size_max;
  Kokkos::parallel_for("shoal::flow::direct_tiled",
                       typename Functor::Policy(space, league, team_size).set_scratch_size(0, bytes),
                       functor);
}

/// The direct sum, by the kernel that suits the backend: flat and vectorised on CPUs, tiled
/// through scratch memory on GPUs. The two differ only in rounding (the SIMD lanes' order).
template <class ExecutionSpace, class MemorySpace>
void direct_flow(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                 Kokkos::View<const double*, MemorySpace> y,
                 Kokkos::View<const double*, MemorySpace> c_re,
                 Kokkos::View<const double*, MemorySpace> c_im, FlowField<MemorySpace> const& out) {
  if constexpr (Kokkos::SpaceAccessibility<ExecutionSpace, Kokkos::HostSpace>::accessible) {
    direct_flow_flat(space, x, y, c_re, c_im, out);
  } else {
    direct_flow_tiled(space, x, y, c_re, c_im, out);
  }
}

/// c_j = (I_f / pi) e^{i theta_j}, from the headings' cosines and sines.
template <class ExecutionSpace, class MemorySpace>
void dipole_strengths(ExecutionSpace const& space, double I_f,
                      Kokkos::View<const double*, MemorySpace> cos_theta,
                      Kokkos::View<const double*, MemorySpace> sin_theta,
                      Kokkos::View<double*, MemorySpace> c_re,
                      Kokkos::View<double*, MemorySpace> c_im) {
  const double scale = I_f / 3.141592653589793238462643383279502884;
  Kokkos::parallel_for(
      "shoal::flow::strengths",
      Kokkos::RangePolicy<ExecutionSpace>(space, 0, cos_theta.extent(0)),
      KOKKOS_LAMBDA(const int j) {
        c_re(j) = scale * cos_theta(j);
        c_im(j) = scale * sin_theta(j);
      });
}

/// Whether v is finite, on any device: Kokkos::isfinite from Kokkos 3.7 on (its Experimental
/// namesake, the only one in 3.4, is gone from 4.0).
KOKKOS_INLINE_FUNCTION bool device_isfinite(double v) {
#if KOKKOS_VERSION >= 30700
  return Kokkos::isfinite(v);
#else
  return Kokkos::Experimental::isfinite(v);
#endif
}

/// How many swimmers have a NaN or infinite position, where neither flow sum (nor the Delaunay)
/// is defined: the step checks before it starts them, the FMM before it builds its tree.
template <class ExecutionSpace, class MemorySpace>
int count_non_finite(ExecutionSpace const& space, Kokkos::View<const double*, MemorySpace> x,
                     Kokkos::View<const double*, MemorySpace> y) {
  int count = 0;
  Kokkos::parallel_reduce(
      "shoal::flow::count_non_finite", Kokkos::RangePolicy<ExecutionSpace>(space, 0, x.extent(0)),
      KOKKOS_LAMBDA(const int i, int& c) {
        if (!device_isfinite(x(i)) || !device_isfinite(y(i))) ++c;
      },
      count);
  return count;
}

}  // namespace shoal
