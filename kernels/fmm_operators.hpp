#pragma once
// The translation operators of the complex FMM for the Cauchy sum Phi(z) = sum_j c_j / (z - z_j),
// from which the flow follows as w = -Phi' and w' = -Phi'' (MODEL.md §2, kernels/flow.hpp).
//
// A box has a centre c and a scale S (its cell's half-diagonal). Coefficients are complex, kept
// as separate (re, im) arrays of p + 1 doubles, and scaled so that every ratio raised to a power
// below is at most about 1 in modulus (no overflow for any p):
//   multipole  Phi(z) = sum_{k=0..p} a_k / (z - c)^{k+1},   alpha_k = a_k / S^k,
//              a_k = sum_j c_j (z_j - c)^k
//   local      Phi(z) = sum_{l=0..p} b_l (z - c)^l,         beta_l  = b_l S^l
// Every operator is exact on what it is given (the shifts of truncated series are polynomial
// identities) except M2L, which truncates; so the whole error is the M2L truncation, which
// fmm_error_bound bounds and fmm_calibrated_error measures. Each operator accumulates (+=) in a fixed order.
#include <algorithm>
#include <cmath>

#include <Kokkos_Core.hpp>

namespace shoal {

/// The largest expansion order the operators' local arrays hold.
constexpr int fmm_max_order = 63;

/// Complex arithmetic on (re, im) pairs, for device code (no std::complex there).
struct Cplx {
  double re, im;
};
KOKKOS_FORCEINLINE_FUNCTION Cplx cmul(Cplx a, Cplx b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
KOKKOS_FORCEINLINE_FUNCTION Cplx cinv(Cplx a) {
  const double s = 1.0 / (a.re * a.re + a.im * a.im);
  return {a.re * s, -a.im * s};
}

/// The sum of 8 SIMD lanes' partial sums, in a fixed order.
KOKKOS_FORCEINLINE_FUNCTION double fmm_lane_sum(const double* s) {
  return ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]));
}

/// The shifts' step for 8 outputs in SIMD lanes: s_i += c_i (v e_i), v complex, c_i real.
KOKKOS_FORCEINLINE_FUNCTION void fmm_lanes_add(const double* c, double v_re, double v_im,
                                               const double* e_re, const double* e_im,
                                               double* s_re, double* s_im) {
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
  for (int i = 0; i < 8; ++i) {
    s_re[i] += c[i] * (v_re * e_re[i] - v_im * e_im[i]);
    s_im[i] += c[i] * (v_re * e_im[i] + v_im * e_re[i]);
  }
}

/// p + 1 rounded up to a multiple of 8: the row length of the shifts' tables (whole SIMD blocks).
KOKKOS_INLINE_FUNCTION constexpr int fmm_padded(int p) { return (p + 1 + 7) / 8 * 8; }

/// The size of the binomial tables for order p (fill_fmm_binomials).
inline int fmm_binomials_size(int p) { return 3 * (p + 1) * fmm_padded(p); }

/// The binomial tables the shifts use, for order p, in one array of fmm_binomials_size(p)
/// doubles, each of p + 1 rows of P8 = fmm_padded(p) (whole SIMD blocks), 0 beyond l, k <= p:
///   the M2M's   m2m[k P8 + l] = C(l, k)       (fmm_m2m_table),
///   the L2L's   l2l[l P8 + m] = C(l, m)       (fmm_l2l_table),
///   the M2L's   m2l[k P8 + l] = C(k + l, k)   (fmm_m2l_table).
/// Filled on the host (the caller copies it to the device).
template <class HostView>
void fill_fmm_binomials(int p, const HostView& table) {
  const int P1 = p + 1, P8 = fmm_padded(p);
  double* m2m = table.data();
  double* l2l = table.data() + P1 * P8;
  double* m2l = table.data() + 2 * P1 * P8;
  // Pascal's rule row by row: C(n, k) = C(n - 1, k - 1) + C(n - 1, k)
  for (int n = 0; n < P1; ++n) {
    for (int k = 0; k < P8; ++k) {
      l2l[n * P8 + k] = k > n ? 0.0 : (k == 0 || k == n) ? 1.0
                                                         : l2l[(n - 1) * P8 + k - 1] +
                                                               l2l[(n - 1) * P8 + k];
    }
  }
  for (int k = 0; k < P1; ++k) {
    for (int l = 0; l < P8; ++l) m2m[k * P8 + l] = l < P1 ? l2l[l * P8 + k] : 0.0;
  }
  // C(k + l, k) = C(k + l - 1, k - 1) + C(k + l - 1, k)
  for (int k = 0; k < P1; ++k) {
    for (int l = 0; l < P8; ++l) {
      m2l[k * P8 + l] = l >= P1                 ? 0.0
                        : (k == 0 || l == 0) ? 1.0
                                             : m2l[(k - 1) * P8 + l] + m2l[k * P8 + l - 1];
    }
  }
}

/// The M2M's, the L2L's and the M2L's table in fill_fmm_binomials' array.
KOKKOS_INLINE_FUNCTION const double* fmm_m2m_table(int /*p*/, const double* binomials) {
  return binomials;
}
KOKKOS_INLINE_FUNCTION const double* fmm_l2l_table(int p, const double* binomials) {
  return binomials + (p + 1) * fmm_padded(p);
}
KOKKOS_INLINE_FUNCTION const double* fmm_m2l_table(int p, const double* binomials) {
  return binomials + 2 * (p + 1) * fmm_padded(p);
}

/// z^0 ... z^n into (re, im), in four interleaved chains (short dependency chains).
KOKKOS_INLINE_FUNCTION void fmm_powers(Cplx z, int n, double* re, double* im) {
  Cplx pw[4];
  pw[0] = {1.0, 0.0};
  pw[1] = z;
  pw[2] = cmul(z, z);
  pw[3] = cmul(pw[2], z);
  const Cplx z4 = cmul(pw[2], pw[2]);
  for (int k = 0; k <= n && k < 4; ++k) {
    re[k] = pw[k].re;
    im[k] = pw[k].im;
  }
  for (int k = 4; k <= n; ++k) {
    const Cplx v = cmul(Cplx{re[k - 4], im[k - 4]}, z4);
    re[k] = v.re;
    im[k] = v.im;
  }
}

/// P2M: adds the sources j in [begin, end) to the scaled multipole (m_re, m_im) of a box with
/// centre (cx, cy) and scale S: alpha_k += c_j ((z_j - c) / S)^k. Eight sources at a time, each
/// in a SIMD lane with its own running power and its own sums; the lanes are summed at the end,
/// in a fixed order (not at every k: a chain of additions that was most of the upward pass).
KOKKOS_INLINE_FUNCTION void fmm_p2m(int p, double cx, double cy, double S, const double* xs,
                                    const double* ys, const double* cr, const double* ci,
                                    int begin, int end, double* m_re, double* m_im) {
  constexpr int lanes = 8;
  double s_re[(fmm_max_order + 1) * lanes], s_im[(fmm_max_order + 1) * lanes];
  for (int i = 0; i < (p + 1) * lanes; ++i) s_re[i] = s_im[i] = 0.0;
  const double inv_S = 1.0 / S;
  for (int j0 = begin; j0 < end; j0 += lanes) {
    double dr[lanes], di[lanes], tr[lanes], ti[lanes];
    for (int t = 0; t < lanes; ++t) {
      const bool in = j0 + t < end;
      const int j = in ? j0 + t : begin;
      dr[t] = (xs[j] - cx) * inv_S;
      di[t] = (ys[j] - cy) * inv_S;
      tr[t] = in ? cr[j] : 0.0;
      ti[t] = in ? ci[j] : 0.0;
    }
    for (int k = 0; k <= p; ++k) {
      double* sr = s_re + k * lanes;
      double* si = s_im + k * lanes;
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
      for (int t = 0; t < lanes; ++t) {
        sr[t] += tr[t];
        si[t] += ti[t];
        const double r = tr[t] * dr[t] - ti[t] * di[t];
        ti[t] = tr[t] * di[t] + ti[t] * dr[t];
        tr[t] = r;
      }
    }
  }
  static_assert(lanes == 8, "fmm_lane_sum adds 8 lanes");
  for (int k = 0; k <= p; ++k) {
    m_re[k] += fmm_lane_sum(s_re + k * lanes);
    m_im[k] += fmm_lane_sum(s_im + k * lanes);
  }
}

/// M2M: adds a child's multipole (centre c_c, scale S_c) to its parent's (centre c_p, scale S_p):
/// a'_l = sum_{k<=l} C(l,k) a_k (c_c - c_p)^{l-k}, i.e. with rho = S_c / S_p and e = (c_c - c_p)/S_p
/// alpha'_l = sum_k C(l,k) (alpha_k rho^k) e^{l-k}. By blocks of 8 l's in SIMD lanes (m2m, rows of
/// fmm_padded(p), fmm_m2m_table), each l's sum over k in order as one at a time would add it.
KOKKOS_INLINE_FUNCTION void fmm_m2m(int p, const double* m2m, const double* a_re,
                                    const double* a_im, double S_c, double dx, double dy,
                                    double S_p, double* out_re, double* out_im) {
  constexpr int pad = 8;  // e^i at [pad + i], zeros below: the lanes' l - k >= -7
  double v_re[fmm_max_order + 1], v_im[fmm_max_order + 1];
  double e_re[pad + fmm_padded(fmm_max_order)], e_im[pad + fmm_padded(fmm_max_order)];
  const int P1 = p + 1, P8 = fmm_padded(p);
  const double rho = S_c / S_p;
  const Cplx e{dx / S_p, dy / S_p};
  double r = 1.0;
  for (int k = 0; k <= p; ++k) {
    v_re[k] = a_re[k] * r;
    v_im[k] = a_im[k] * r;
    r *= rho;
  }
  for (int i = 0; i < pad; ++i) e_re[i] = e_im[i] = 0.0;
  Cplx ek{1.0, 0.0};
  for (int k = 0; k < P8; ++k) {
    e_re[pad + k] = ek.re;
    e_im[pad + k] = ek.im;
    ek = cmul(ek, e);
  }
  for (int lb = 0; lb < P1; lb += 8) {
    double s_re[8], s_im[8];
    for (int i = 0; i < 8; ++i) s_re[i] = s_im[i] = 0.0;
    const int last = lb + 7 < p ? lb + 7 : p;
    for (int k = 0; k <= last; ++k) {
      // C(l, k), 0 where l < k
      fmm_lanes_add(m2m + k * P8 + lb, v_re[k], v_im[k], e_re + pad + lb - k,
                    e_im + pad + lb - k, s_re, s_im);
    }
    for (int i = 0; i < 8 && lb + i <= p; ++i) {
      out_re[lb + i] += s_re[i];
      out_im[lb + i] += s_im[i];
    }
  }
}

/// M2L: adds the local expansion about a target box (centre c_A, scale S_A) of a source box's
/// multipole (centre c_B, scale S_B); (dx, dy) = c_A - c_B = D, t = 1/D:
/// b_l = (-1)^l sum_k C(k+l, k) a_k t^{k+l+1}, i.e.
/// beta_l = (-S_A t)^l t sum_k C(k+l, k) alpha_k (S_B t)^k.
/// The sum over k is a fixed real matrix (m2l, rows of fmm_padded(p)) times a complex vector,
/// by blocks of 8 l's held in registers, the even and the odd k in sums of their own: four
/// independent chains of fused multiply-adds, where two left the FMA's latency the bound.
KOKKOS_INLINE_FUNCTION void fmm_m2l(int p, const double* m2l, const double* a_re,
                                    const double* a_im, double S_B, double dx, double dy,
                                    double S_A, double* out_re, double* out_im) {
  double u_re[fmm_max_order + 1], u_im[fmm_max_order + 1];
  double g_re[fmm_max_order + 1], g_im[fmm_max_order + 1];
  double s_re[fmm_padded(fmm_max_order)], s_im[fmm_padded(fmm_max_order)];
  const Cplx t = cinv(Cplx{dx, dy});
  fmm_powers(Cplx{S_B * t.re, S_B * t.im}, p, u_re, u_im);
  fmm_powers(Cplx{-S_A * t.re, -S_A * t.im}, p, g_re, g_im);
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
  for (int k = 0; k <= p; ++k) {
    const double ur = a_re[k] * u_re[k] - a_im[k] * u_im[k];
    const double ui = a_re[k] * u_im[k] + a_im[k] * u_re[k];
    u_re[k] = ur;
    u_im[k] = ui;
  }
  const int P1 = p + 1, P8 = fmm_padded(p);
  for (int lb = 0; lb < P1; lb += 8) {
    double e_re[8], e_im[8], o_re[8], o_im[8];
    for (int i = 0; i < 8; ++i) e_re[i] = e_im[i] = o_re[i] = o_im[i] = 0.0;
    int k = 0;
    for (; k + 1 <= p; k += 2) {
      const double* row = m2l + k * P8 + lb;
      const double* next = row + P8;
      const double ur = u_re[k], ui = u_im[k], vr = u_re[k + 1], vi = u_im[k + 1];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
      for (int i = 0; i < 8; ++i) {
        e_re[i] += row[i] * ur;
        e_im[i] += row[i] * ui;
        o_re[i] += next[i] * vr;
        o_im[i] += next[i] * vi;
      }
    }
    if (k <= p) {  // p even: the last k
      const double* row = m2l + k * P8 + lb;
      const double ur = u_re[k], ui = u_im[k];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
      for (int i = 0; i < 8; ++i) {
        e_re[i] += row[i] * ur;
        e_im[i] += row[i] * ui;
      }
    }
    for (int i = 0; i < 8; ++i) {
      s_re[lb + i] = e_re[i] + o_re[i];
      s_im[lb + i] = e_im[i] + o_im[i];
    }
  }
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
  for (int l = 0; l <= p; ++l) {
    const double f_re = t.re * g_re[l] - t.im * g_im[l];
    const double f_im = t.re * g_im[l] + t.im * g_re[l];
    out_re[l] += f_re * s_re[l] - f_im * s_im[l];
    out_im[l] += f_re * s_im[l] + f_im * s_re[l];
  }
}

/// L2L: adds a parent's local expansion (centre c_p, scale S_p) re-centred on a child (centre
/// c_c, scale S_c): b'_m = sum_{l>=m} C(l,m) b_l (c_c - c_p)^{l-m}, i.e. with e = (c_c - c_p)/S_p
/// and rho = S_c / S_p, beta'_m = rho^m sum_{l>=m} C(l,m) beta_l e^{l-m}. By blocks of 8 m's in
/// SIMD lanes (l2l, rows of fmm_padded(p), fmm_l2l_table), each m's sum over l in order.
KOKKOS_INLINE_FUNCTION void fmm_l2l(int p, const double* l2l, const double* b_re,
                                    const double* b_im, double S_p, double dx, double dy,
                                    double S_c, double* out_re, double* out_im) {
  // e^(top - i) at [i] for i <= top = P8 - 1, zeros above: the lanes read e^(l - m) ascending
  constexpr int pad = 8;
  double e_re[pad + fmm_padded(fmm_max_order)], e_im[pad + fmm_padded(fmm_max_order)];
  const int P1 = p + 1, P8 = fmm_padded(p), top = P8 - 1;
  const Cplx e{dx / S_p, dy / S_p};
  Cplx ek{1.0, 0.0};
  for (int k = 0; k <= top; ++k) {
    e_re[top - k] = ek.re;
    e_im[top - k] = ek.im;
    ek = cmul(ek, e);
  }
  for (int i = 0; i < pad; ++i) e_re[top + 1 + i] = e_im[top + 1 + i] = 0.0;
  const double rho = S_c / S_p;
  double r = 1.0;
  for (int mb = 0; mb < P1; mb += 8) {
    double s_re[8], s_im[8];
    for (int i = 0; i < 8; ++i) s_re[i] = s_im[i] = 0.0;
    for (int l = mb; l <= p; ++l) {
      // C(l, m), 0 where m > l
      fmm_lanes_add(l2l + l * P8 + mb, b_re[l], b_im[l], e_re + top - l + mb, e_im + top - l + mb,
                    s_re, s_im);
    }
    for (int i = 0; i < 8 && mb + i <= p; ++i) {
      out_re[mb + i] += r * s_re[i];
      out_im[mb + i] += r * s_im[i];
      r *= rho;
    }
  }
}

/// L2P: the local expansion's first and second derivatives at z, (dx, dy) = z - c:
/// Phi'(z) = (1/S) sum_{l>=1} l beta_l zeta^{l-1}, Phi''(z) = (1/S^2) sum_{l>=2} l (l-1) beta_l
/// zeta^{l-2}, zeta = (z - c)/S, by Horner. Returns them in d1 and d2.
KOKKOS_INLINE_FUNCTION void fmm_l2p(int p, const double* b_re, const double* b_im, double S,
                                    double dx, double dy, Cplx& d1, Cplx& d2) {
  const double inv_S = 1.0 / S;
  const Cplx zeta{dx * inv_S, dy * inv_S};
  Cplx h1{0.0, 0.0}, h2{0.0, 0.0};
  for (int l = p; l >= 1; --l) {
    h1 = cmul(h1, zeta);
    h1.re += l * b_re[l];
    h1.im += l * b_im[l];
    if (l >= 2) {
      h2 = cmul(h2, zeta);
      h2.re += double(l) * (l - 1) * b_re[l];
      h2.im += double(l) * (l - 1) * b_im[l];
    }
  }
  d1 = {h1.re * inv_S, h1.im * inv_S};
  d2 = {h2.re * inv_S * inv_S, h2.im * inv_S * inv_S};
}

/// The multipole's Phi, Phi' and Phi'' at z (for tests): (dx, dy) = z - c, outside the box.
KOKKOS_INLINE_FUNCTION void fmm_m2p(int p, const double* a_re, const double* a_im, double S,
                                    double dx, double dy, Cplx& f, Cplx& d1, Cplx& d2) {
  // Phi = sum_k alpha_k S^k / zeta^{k+1}; with q = S / (z - c): Phi = (1/S) sum alpha_k q^{k+1}
  const Cplx q = cinv(Cplx{dx / S, dy / S});
  Cplx h{0.0, 0.0}, h1{0.0, 0.0}, h2{0.0, 0.0};
  for (int k = p; k >= 0; --k) {
    h = cmul(h, q);
    h.re += a_re[k];
    h.im += a_im[k];
    h1 = cmul(h1, q);
    h1.re += (k + 1) * a_re[k];
    h1.im += (k + 1) * a_im[k];
    h2 = cmul(h2, q);
    h2.re += double(k + 1) * (k + 2) * a_re[k];
    h2.im += double(k + 1) * (k + 2) * a_im[k];
  }
  const double inv_S = 1.0 / S;
  const Cplx q2 = cmul(q, q);
  f = cmul(h, q);
  f = {f.re * inv_S, f.im * inv_S};
  d1 = cmul(h1, q2);  // Phi' = -sum (k+1) a_k / zeta^{k+2}
  d1 = {-d1.re * inv_S * inv_S, -d1.im * inv_S * inv_S};
  d2 = cmul(h2, cmul(q2, q));  // Phi'' = sum (k+1)(k+2) a_k / zeta^{k+3}
  d2 = {d2.re * inv_S * inv_S * inv_S, d2.im * inv_S * inv_S * inv_S};
}

/// The local expansion's Phi at z (for tests): (dx, dy) = z - c.
KOKKOS_INLINE_FUNCTION Cplx fmm_local_value(int p, const double* b_re, const double* b_im,
                                            double S, double dx, double dy) {
  const Cplx zeta{dx / S, dy / S};
  Cplx h{0.0, 0.0};
  for (int l = p; l >= 0; --l) {
    h = cmul(h, zeta);
    h.re += b_re[l];
    h.im += b_im[l];
  }
  return h;
}

/// \brief A bound on the relative error, after M2L and the local expansion, of one source's
/// term in Phi^{(m)} (m = 1 for U, m = 2 for w'), for boxes that pass the separation criterion
/// max(R_B / (d - R_A), R_A / (d - R_B)) <= theta (R: the box's points' largest distance from
/// its centre, d = |c_A - c_B|; docs/MODEL.md §3).
///
/// With D = c_A - c_B, zeta = z - c_A, eta = z_j - c_B, x = R_B / d, y = R_A / d:
///   1/(D + zeta - eta) = sum_{k,l} C(k+l, k) eta^k (-zeta)^l / D^{k+l+1},
/// of which the FMM keeps k <= p (multipole) and l <= p (local); M2M, L2L and L2P are exact on
/// what they keep. The omitted terms' m-th zeta-derivative is at most d^{-m-1} times
///   sum_{k>p} x^k (k+1)...(k+m) / (1-y)^{k+1+m}  +  sum_{l>p} l!/(l-m)! y^{l-m} / (1-x)^{l+1}
/// (the first: k > p, every l; the second: l > p, every k), and the term itself is at least
/// m! / ((1 + x + y) d)^{m+1}. The ratio grows with x and y, so its largest value over the
/// accepted region lies on the boundary x = theta (1 - y) (or its mirror), which is sampled.
inline double fmm_error_bound(int p, double theta, int m) {
  auto ratio = [&](double x, double y) {
    // sum_{k>p} (x/(1-y))^k (k+1)...(k+m) / (1-y)^{1+m}
    double first = 0.0;
    if (x > 0) {
      const double rho = x / (1 - y);
      double power = std::pow(rho, p + 1);
      for (int k = p + 1; k < p + 100000; ++k, power *= rho) {
        double rising = 1.0;
        for (int i = 1; i <= m; ++i) rising *= double(k + i);
        const double term = power * rising;
        first += term;
        if (term < 1e-17 * first) break;
      }
      first /= std::pow(1 - y, 1 + m);
    }
    // sum_{l>p} l!/(l-m)! y^{l-m} / (1-x)^{l+1} = y^-m / (1-x) sum (y/(1-x))^l l!/(l-m)!
    double second = 0.0;
    if (y > 0) {
      const double rho = y / (1 - x);
      double power = std::pow(rho, p + 1);
      for (int l = p + 1; l < p + 100000; ++l, power *= rho) {
        double falling = 1.0;
        for (int i = 0; i < m; ++i) falling *= double(l - i);
        const double term = power * falling;
        second += term;
        if (term < 1e-17 * second) break;
      }
      second /= std::pow(y, m) * (1 - x);
    }
    double factorial = 1.0;
    for (int i = 2; i <= m; ++i) factorial *= i;
    return (first + second) * std::pow(1 + x + y, m + 1) / factorial;
  };
  const double corner = theta / (1 + theta);
  double worst = 0.0;
  constexpr int samples = 64;
  for (int s = 0; s <= samples; ++s) {
    const double y = corner * s / samples, x = theta * (1 - y);  // x / (1 - y) = theta
    worst = std::max(worst, std::max(ratio(x, y), ratio(y, x)));
  }
  return worst;
}

/// \brief The FMM's measured error at each order p = 1 ... fmm_calibrated_orders, at theta =
/// fmm_calibrated_theta with the leaves of fmm_leaf_size_for (kernels/fmm.hpp): the largest, over
/// the calibration's schools, of
///   max_i |U_fmm,i - U_i| / A_i  and  max_i |w'_fmm,i - w'_i| / B_i,
///   A_i = sum_{j != i} |c_j| / |z_i - z_j|^2,  B_i = sum_{j != i} 2 |c_j| / |z_i - z_j|^3,
/// against the direct sum (perf/shoal_fmm_accuracy; the schools: a uniform disc, two distant
/// clusters and pieces of a run's school at T = 20, at 10^3, 3x10^3 and 10^4 fish), made
/// non-increasing in p (orders up to 12 were measured with leaves of 32, and lie above the errors
/// of leaves of 64 on the same schools). A run's school is the worst of them by 100 to 500 times:
/// its fish keep their distances, so the far field is a larger part of each fish's terms.
/// fmm_error_bound, a bound on every far source's term, is 10^5 to 10^9 times above these (it
/// assumes that every far source sits at the separation's worst corner and that nothing
/// cancels); from p = 48 on the error is round-off (about 6e-15).
constexpr double fmm_calibrated_theta = 0.5;
constexpr int fmm_calibrated_orders = 48;
/// The measured error times this is at most the tolerance (the schools of the calibration vary
/// by up to 2x in error at one order).
constexpr double fmm_calibration_margin = 1.5;
inline double fmm_calibrated_error(int p) {
  static constexpr double measured[fmm_calibrated_orders] = {
      5.0e-1, 3.1e-1, 2.1e-1, 1.5e-1, 8.7e-2, 5.0e-2, 2.7e-2, 1.5e-2,
      7.2e-3, 3.7e-3, 1.9e-3, 8.9e-4, 3.8e-4, 2.1e-4, 1.2e-4, 5.8e-5,
      3.0e-5, 1.5e-5, 7.3e-6, 3.6e-6, 1.7e-6, 7.9e-7, 3.7e-7, 1.7e-7,
      7.5e-8, 3.4e-8, 1.5e-8, 6.6e-9, 2.9e-9, 1.3e-9, 6.8e-10, 3.2e-10,
      2.0e-10, 9.1e-11, 5.0e-11, 2.4e-11, 1.3e-11, 6.7e-12, 3.2e-12, 1.8e-12,
      8.2e-13, 4.6e-13, 2.3e-13, 1.2e-13, 6.2e-14, 2.9e-14, 1.7e-14, 7.6e-15};
  return p >= 1 && p <= fmm_calibrated_orders ? measured[p - 1] : 1.0;
}

/// The order for a tolerance: at the calibrated theta, the smallest p whose measured error
/// (fmm_calibrated_error) times the margin is at most the tolerance, so that the error of U and
/// of w', relative to the size of each fish's terms, lies below the tolerance and not far below
/// it; at any other theta, the smallest p whose bound on U (m = 1) and on w' (m = 2) is at most
/// the tolerance (fmm_error_bound, far looser). -1 where no order reaches it.
inline int fmm_order_for(double tolerance, double theta) {
  if (theta == fmm_calibrated_theta) {
    for (int p = 1; p <= fmm_calibrated_orders; ++p) {
      if (fmm_calibration_margin * fmm_calibrated_error(p) <= tolerance) return p;
    }
    return -1;
  }
  auto enough = [&](int p) {
    return fmm_error_bound(p, theta, 1) <= tolerance && fmm_error_bound(p, theta, 2) <= tolerance;
  };
  if (!enough(fmm_max_order)) return -1;
  int lo = 0, hi = fmm_max_order;  // enough(hi), and not enough(lo) (p = 0 is never enough)
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (enough(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace shoal
