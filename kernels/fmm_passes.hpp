#pragma once
// The FMM's passes (kernels/fmm.hpp, step 4): P2M at the leaves, M2M up the tree, M2L across the
// interaction lists, L2L down, then per point L2P and the near field's P2P, into the FlowField.
// Each box's and each point's sums run in one thread in a fixed order. A member of FmmFlow,
// included by kernels/fmm.hpp after the class.
#include "kernels/fmm.hpp"

namespace shoal {

template <class ExecutionSpace>
void FmmFlow<ExecutionSpace>::evaluate(ExecutionSpace const& space,
                                       FlowField<memory_space> const& out) {
  const int p = order_;
  const int P1 = p + 1;
  const int stride = 2 * P1;
  const int boxes = boxes_;
  ensure(multipole_, std::size_t(boxes) * stride, "shoal::fmm::multipole");
  ensure(local_, std::size_t(boxes) * stride, "shoal::fmm::local");
  auto mp = multipole_, lc = local_;
  auto b = begin_, e = end_, par = parent_, cb = child_begin_, cc = child_count_;
  auto cx = cx_, cy = cy_, scale = scale_;
  auto xs = xs_, ys = ys_, cr = cr_, ci = ci_;
  auto binom = binomials_;
  using Dynamic = Kokkos::RangePolicy<ExecutionSpace, Kokkos::Schedule<Kokkos::Dynamic>>;

  Kokkos::Timer timer;
  // Upward: the deepest boxes first; a leaf from its points, a box from its children in order.
  for (int d = int(depth_start_.size()) - 2; d >= 0; --d) {
    Kokkos::parallel_for(
        "shoal::fmm::upward", Dynamic(space, depth_start_[d], depth_start_[d + 1]),
        KOKKOS_LAMBDA(const int box) {
          double* m_re = mp.data() + std::size_t(box) * stride;
          double* m_im = m_re + P1;
          for (int k = 0; k < P1; ++k) m_re[k] = m_im[k] = 0.0;
          if (cc(box) == 0) {
            fmm_p2m(p, cx(box), cy(box), scale(box), xs.data(), ys.data(), cr.data(), ci.data(),
                    b(box), e(box), m_re, m_im);
          } else {
            for (int c = cb(box); c < cb(box) + cc(box); ++c) {
              const double* a_re = mp.data() + std::size_t(c) * stride;
              fmm_m2m(p, fmm_m2m_table(p, binom.data()), a_re, a_re + P1, scale(c),
                      cx(c) - cx(box), cy(c) - cy(box), scale(box), m_re, m_im);
            }
          }
        });
  }
  space.fence();
  stats_.upward = timer.seconds();
  timer.reset();
  // M2L into every box, its sources in list order.
  auto m2l_off = m2l_offsets_, m2l_src = m2l_sources_;
  Kokkos::parallel_for(
      "shoal::fmm::m2l", Dynamic(space, 0, boxes), KOKKOS_LAMBDA(const int box) {
        double* l_re = lc.data() + std::size_t(box) * stride;
        double* l_im = l_re + P1;
        for (int k = 0; k < P1; ++k) l_re[k] = l_im[k] = 0.0;
        const double* table = fmm_m2l_table(p, binom.data());
        for (int s = m2l_off(box); s < m2l_off(box + 1); ++s) {
          const int src = m2l_src(s);
          const double* a_re = mp.data() + std::size_t(src) * stride;
          fmm_m2l(p, table, a_re, a_re + P1, scale(src), cx(box) - cx(src), cy(box) - cy(src),
                  scale(box), l_re, l_im);
        }
      });
  space.fence();
  stats_.m2l_seconds = timer.seconds();
  timer.reset();
  // Downward: each box adds its parent's complete local expansion.
  for (int d = 1; d + 1 < int(depth_start_.size()); ++d) {
    Kokkos::parallel_for(
        "shoal::fmm::downward", Dynamic(space, depth_start_[d], depth_start_[d + 1]),
        KOKKOS_LAMBDA(const int box) {
          const int pa = par(box);
          double* l_re = lc.data() + std::size_t(box) * stride;
          const double* q_re = lc.data() + std::size_t(pa) * stride;
          fmm_l2l(p, fmm_l2l_table(p, binom.data()), q_re, q_re + P1, scale(pa),
                  cx(box) - cx(pa), cy(box) - cy(pa), scale(box), l_re, l_re + P1);
        });
  }
  space.fence();
  stats_.downward = timer.seconds();
  timer.reset();
  // Every point: its leaf's local expansion and the direct sums over the near leaves.
  auto leaf_of = leaf_of_;
  auto p2p_off = p2p_offsets_, p2p_src = p2p_sources_;
  auto index = index_;
  auto u = out.u, v = out.v, dw_re = out.dw_re, dw_im = out.dw_im;
  static_assert(lanes == 8, "fmm_lane_sum adds 8 lanes");
  const bool by_block =
      evaluation_ == FmmEvaluation::by_block ||
      (evaluation_ == FmmEvaluation::automatic &&
       Kokkos::SpaceAccessibility<ExecutionSpace, Kokkos::HostSpace>::accessible);
  if (by_block) {
    // A block of one leaf's targets. Its near sources are gathered, a chunk at a time, into
    // local arrays padded to whole lanes (copies of a source with no strength), and each target
    // sums them in lanes of 8 sources (vectorised over the sources, so that a leaf's point count
    // wastes no lanes), then adds the lanes in a fixed order: the sums do not depend on the
    // number of threads.
    auto block_leaf = block_leaf_, block_first = block_first_;
    Kokkos::parallel_for(
        "shoal::fmm::evaluate_blocks", Dynamic(space, 0, blocks_), KOKKOS_LAMBDA(const int w) {
          const int leaf = block_leaf(w);
          const int first = block_first(w);
          const int count = e(leaf) - first < block ? e(leaf) - first : block;
          const double* l_re = lc.data() + std::size_t(leaf) * stride;
          const double* l_im = l_re + P1;
          const double S = scale(leaf), inv_S = 1.0 / S;
          const double ccx = cx(leaf), ccy = cy(leaf);
          const double* KOKKOS_RESTRICT px = xs.data();
          const double* KOKKOS_RESTRICT py = ys.data();
          const double* KOKKOS_RESTRICT pr = cr.data();
          const double* KOKKOS_RESTRICT pi = ci.data();
          double near_a[block], near_b[block], near_c[block], near_d[block];
          for (int t = 0; t < count; ++t) near_a[t] = near_b[t] = near_c[t] = near_d[t] = 0.0;
          double gx[gathered], gy[gathered], gr[gathered], gi[gathered];
          const int list_end = p2p_off(leaf + 1);
          int s = p2p_off(leaf);
          int j = s < list_end ? b(p2p_src(s)) : 0;
          while (s < list_end) {
            int m = 0;
            while (m < gathered && s < list_end) {
              const int stop = e(p2p_src(s));
              const int take = stop - j < gathered - m ? stop - j : gathered - m;
              for (int k = 0; k < take; ++k) {
                gx[m + k] = px[j + k];
                gy[m + k] = py[j + k];
                gr[m + k] = pr[j + k];
                gi[m + k] = pi[j + k];
              }
              m += take;
              j += take;
              if (j == stop && ++s < list_end) j = b(p2p_src(s));
            }
            for (; m % lanes != 0; ++m) {
              gx[m] = gx[m - 1];
              gy[m] = gy[m - 1];
              gr[m] = gi[m] = 0.0;
            }
            for (int t = 0; t < count; ++t) {
              const double tx = px[first + t], ty = py[first + t];
              double a[lanes], bb[lanes], c[lanes], d[lanes];
              for (int l = 0; l < lanes; ++l) a[l] = bb[l] = c[l] = d[l] = 0.0;
              for (int q = 0; q < m; q += lanes) {
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
                for (int l = 0; l < lanes; ++l) {
                  accumulate_dipole_near(tx - gx[q + l], ty - gy[q + l], gr[q + l], gi[q + l],
                                         a[l], bb[l], c[l], d[l]);
                }
              }
              near_a[t] += fmm_lane_sum(a);
              near_b[t] += fmm_lane_sum(bb);
              near_c[t] += fmm_lane_sum(c);
              near_d[t] += fmm_lane_sum(d);
            }
          }
          // Lanes of 8 targets for the L2P (the last ones repeat target 0 and are dropped).
          for (int t0 = 0; t0 < count; t0 += lanes) {
            double tx[lanes], ty[lanes];
            for (int t = 0; t < lanes; ++t) {
              const int i = first + (t0 + t < count ? t0 + t : 0);
              tx[t] = px[i];
              ty[t] = py[i];
            }
            // L2P by Horner: h1 -> S Phi', h2 -> S^2 Phi''
            double zr[lanes], zi[lanes], h1r[lanes], h1i[lanes], h2r[lanes], h2i[lanes];
            for (int t = 0; t < lanes; ++t) {
              zr[t] = (tx[t] - ccx) * inv_S;
              zi[t] = (ty[t] - ccy) * inv_S;
              h1r[t] = h1i[t] = h2r[t] = h2i[t] = 0.0;
            }
            for (int l = p; l >= 2; --l) {
              const double c1r = l * l_re[l], c1i = l * l_im[l];
              const double c2r = double(l) * (l - 1) * l_re[l];
              const double c2i = double(l) * (l - 1) * l_im[l];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
              for (int t = 0; t < lanes; ++t) {
                const double r1 = h1r[t] * zr[t] - h1i[t] * zi[t] + c1r;
                const double i1 = h1r[t] * zi[t] + h1i[t] * zr[t] + c1i;
                const double r2 = h2r[t] * zr[t] - h2i[t] * zi[t] + c2r;
                const double i2 = h2r[t] * zi[t] + h2i[t] * zr[t] + c2i;
                h1r[t] = r1;
                h1i[t] = i1;
                h2r[t] = r2;
                h2i[t] = i2;
              }
            }
            const int used = count - t0 < lanes ? count - t0 : lanes;
            for (int t = 0; t < used; ++t) {
              // the last Horner step of h1 (l = 1); then w = -Phi' (far) + near, and
              // w' = -Phi'' (far) - 2 (near sum of c / (z - z_j)^3)
              const double r1 = h1r[t] * zr[t] - h1i[t] * zi[t] + l_re[1];
              const double i1 = h1r[t] * zi[t] + h1i[t] * zr[t] + l_im[1];
              const int k = index(first + t0 + t);
              u(k) = near_a[t0 + t] - r1 * inv_S;
              v(k) = -(near_b[t0 + t] - i1 * inv_S);
              dw_re(k) = -2.0 * near_c[t0 + t] - h2r[t] * inv_S * inv_S;
              dw_im(k) = -2.0 * near_d[t0 + t] - h2i[t] * inv_S * inv_S;
            }
          }
        });
  } else {
    Kokkos::parallel_for(
        "shoal::fmm::evaluate_points", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n_),
        KOKKOS_LAMBDA(const int i) {
          const int leaf = leaf_of(i);
          const double xi = xs(i), yi = ys(i);
          const double* l_re = lc.data() + std::size_t(leaf) * stride;
          Cplx d1, d2;
          fmm_l2p(p, l_re, l_re + P1, scale(leaf), xi - cx(leaf), yi - cy(leaf), d1, d2);
          double w_re = 0.0, w_im = 0.0, w3_re = 0.0, w3_im = 0.0;
          for (int s = p2p_off(leaf); s < p2p_off(leaf + 1); ++s) {
            const int src = p2p_src(s);
            for (int j = b(src); j < e(src); ++j) {
              accumulate_dipole_near(xi - xs(j), yi - ys(j), cr(j), ci(j), w_re, w_im, w3_re,
                                     w3_im);
            }
          }
          const int k = index(i);
          u(k) = w_re - d1.re;
          v(k) = -(w_im - d1.im);
          dw_re(k) = -2.0 * w3_re - d2.re;
          dw_im(k) = -2.0 * w3_im - d2.im;
        });
  }
  space.fence();
  stats_.evaluate = timer.seconds();
}

}  // namespace shoal
