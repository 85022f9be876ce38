// The FMM (kernels/fmm.hpp): each translation operator against the expansion it should
// reproduce, the error bound against its worst case, and the whole method against the direct
// sum on uniform discs, distant clusters and strongly clustered schools, N = 10 ... 2x10^5, at
// tolerances 1e-6, 1e-10 and 1e-13; the calibrated order's error between tol / 1000 and tol at
// every tolerance from 1e-3 to 1e-12 (discs, clusters, a run's school); the thread count and the
// evaluation path change nothing;
// a simulation with the FMM follows the direct sum's to 1e-8 over 100 steps.
#include <cmath>
#include <complex>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <random>
#include <type_traits>

#include "kernels/flow.hpp"
#include "kernels/fmm.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"
#include "test_backend.hpp"
#include "test_helpers.hpp"

namespace shoal::test {
namespace {

using C = std::complex<double>;
constexpr double fmm_pi = 3.141592653589793238462643383279502884;

/// Sources: positions and complex strengths.
struct Sources {
  std::vector<double> x, y, c_re, c_im;
  std::size_t size() const { return x.size(); }
};

Sources sources_in_disc(int n, double cx, double cy, double radius, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Sources s;
  for (int i = 0; i < n; ++i) {
    const double r = radius * std::sqrt(unit(gen)), a = 2 * fmm_pi * unit(gen);
    const double t = 2 * fmm_pi * unit(gen);
    s.x.push_back(cx + r * std::cos(a));
    s.y.push_back(cy + r * std::sin(a));
    s.c_re.push_back(0.01 / fmm_pi * std::cos(t));
    s.c_im.push_back(0.01 / fmm_pi * std::sin(t));
  }
  return s;
}

void append(Sources& a, const Sources& b) {
  a.x.insert(a.x.end(), b.x.begin(), b.x.end());
  a.y.insert(a.y.end(), b.y.begin(), b.y.end());
  a.c_re.insert(a.c_re.end(), b.c_re.begin(), b.c_re.end());
  a.c_im.insert(a.c_im.end(), b.c_im.begin(), b.c_im.end());
}

/// Phi, Phi', Phi'' of the sources at z by the direct sum.
struct Derivatives {
  C f, d1, d2;
};
Derivatives direct_phi(const Sources& s, C z) {
  Derivatives r{};
  for (std::size_t j = 0; j < s.size(); ++j) {
    const C q = 1.0 / (z - C(s.x[j], s.y[j]));
    const C c(s.c_re[j], s.c_im[j]);
    r.f += c * q;
    r.d1 -= c * q * q;
    r.d2 += 2.0 * c * q * q * q;
  }
  return r;
}

double rel(C a, C b) { return std::abs(a - b) / std::abs(b); }

struct Expansion {
  int p;
  double cx, cy, S;
  std::vector<double> re, im;
  Expansion(int p_, double cx_, double cy_, double S_)
      : p(p_), cx(cx_), cy(cy_), S(S_), re(p_ + 1, 0.0), im(p_ + 1, 0.0) {}
};

Expansion p2m(const Sources& s, int p, double cx, double cy, double S) {
  Expansion m(p, cx, cy, S);
  fmm_p2m(p, cx, cy, S, s.x.data(), s.y.data(), s.c_re.data(), s.c_im.data(), 0,
          int(s.size()), m.re.data(), m.im.data());
  return m;
}

Derivatives m2p(const Expansion& m, C z) {
  Cplx f, d1, d2;
  fmm_m2p(m.p, m.re.data(), m.im.data(), m.S, z.real() - m.cx, z.imag() - m.cy, f, d1, d2);
  return {C(f.re, f.im), C(d1.re, d1.im), C(d2.re, d2.im)};
}

Derivatives l2p(const Expansion& l, C z) {
  Cplx d1, d2;
  fmm_l2p(l.p, l.re.data(), l.im.data(), l.S, z.real() - l.cx, z.imag() - l.cy, d1, d2);
  const Cplx f = fmm_local_value(l.p, l.re.data(), l.im.data(), l.S, z.real() - l.cx,
                                 z.imag() - l.cy);
  return {C(f.re, f.im), C(d1.re, d1.im), C(d2.re, d2.im)};
}

std::vector<double> binomials(int p) {
  std::vector<double> t(fmm_binomials_size(p));
  struct Wrap {
    double* p;
    double* data() const { return p; }
  } w{t.data()};
  fill_fmm_binomials(p, w);
  return t;
}

C point_on_circle(C centre, double r, int k, int of) {
  return centre + std::polar(r, 2 * fmm_pi * (k + 0.37) / of);
}

TEST(SHOAL_TEST_SUITE, fmm_p2m_reproduces_the_direct_sum_outside_the_box) {
  const int p = 40;
  const Sources s = sources_in_disc(200, 1.0, -2.0, 1.0, 3);
  const Expansion m = p2m(s, p, 1.0, -2.0, 1.5);
  for (int k = 0; k < 16; ++k) {
    // at distance 4 from a disc of radius 1: the truncation is about 4^-41 of the terms
    const C z = point_on_circle(C(1.0, -2.0), 4.0, k, 16);
    const Derivatives a = m2p(m, z), b = direct_phi(s, z);
    EXPECT_LT(rel(a.f, b.f), 1e-13);
    EXPECT_LT(rel(a.d1, b.d1), 1e-13);
    EXPECT_LT(rel(a.d2, b.d2), 1e-13);
  }
}

TEST(SHOAL_TEST_SUITE, fmm_m2m_of_the_children_is_the_parents_own_p2m) {
  // The shift of truncated moments is exact: M2M of four children's P2M equals P2M into the
  // parent, coefficient by coefficient, to round-off.
  const int p = 30;
  const std::vector<double> table = binomials(p);
  const double h = 1.0;  // parent: centre (0, 0), half-width 1; children: quadrants
  Expansion parent(p, 0.0, 0.0, h * std::sqrt(2.0));
  Sources all;
  for (int q = 0; q < 4; ++q) {
    const double cx = (q & 1 ? 0.5 : -0.5) * h, cy = (q & 2 ? 0.5 : -0.5) * h;
    const Sources s = sources_in_disc(50, cx, cy, 0.5 * h, 10 + q);
    append(all, s);
    const Expansion child = p2m(s, p, cx, cy, 0.5 * h * std::sqrt(2.0));
    fmm_m2m(p, fmm_m2m_table(p, table.data()), child.re.data(), child.im.data(), child.S, cx, cy,
            parent.S, parent.re.data(), parent.im.data());
  }
  const Expansion direct = p2m(all, p, 0.0, 0.0, parent.S);
  double scale = 0;
  for (int k = 0; k <= p; ++k) scale = std::max(scale, std::abs(C(direct.re[k], direct.im[k])));
  for (int k = 0; k <= p; ++k) {
    EXPECT_LT(std::abs(C(parent.re[k] - direct.re[k], parent.im[k] - direct.im[k])), 1e-13 * scale)
        << "k = " << k;
  }
  // and the shifted multipole still gives the direct sum far away
  for (int k = 0; k < 8; ++k) {
    const C z = point_on_circle(0.0, 8.0, k, 8);
    EXPECT_LT(rel(m2p(parent, z).d1, direct_phi(all, z).d1), 1e-12);
  }
}

TEST(SHOAL_TEST_SUITE, fmm_m2l_local_equals_the_multipole_inside_the_target_disc) {
  const int p = 40;
  const std::vector<double> table = binomials(p);
  const C source(0.0, 0.0), target(5.0, 3.0);
  const Sources s = sources_in_disc(100, source.real(), source.imag(), 1.0, 5);
  const Expansion m = p2m(s, p, source.real(), source.imag(), 1.2);
  Expansion local(p, target.real(), target.imag(), 0.9);
  const C D = target - source;
  fmm_m2l(p, fmm_m2l_table(p, table.data()), m.re.data(), m.im.data(), m.S, D.real(), D.imag(),
          local.S, local.re.data(), local.im.data());
  for (int k = 0; k < 16; ++k) {
    // |D| = 5.8; the target disc of radius 1 and source disc of radius 1: ratio 1/4.8
    const C z = point_on_circle(target, k < 8 ? 1.0 : 0.3, k, 8);
    const Derivatives a = l2p(local, z), b = m2p(m, z), c = direct_phi(s, z);
    EXPECT_LT(rel(a.f, b.f), 1e-12);
    EXPECT_LT(rel(a.d1, b.d1), 1e-12);
    EXPECT_LT(rel(a.d2, b.d2), 1e-12);
    EXPECT_LT(rel(a.d1, c.d1), 1e-12);
    EXPECT_LT(rel(a.d2, c.d2), 1e-12);
  }
}

TEST(SHOAL_TEST_SUITE, fmm_l2l_shifted_local_equals_the_parents_inside_the_child) {
  // A local expansion (polynomial) re-centred is the same polynomial.
  const int p = 35;
  const std::vector<double> table = binomials(p);
  const Sources s = sources_in_disc(60, 9.0, -7.0, 1.0, 8);
  const Expansion m = p2m(s, p, 9.0, -7.0, 1.0);
  Expansion parent(p, 0.0, 0.0, std::sqrt(2.0));
  fmm_m2l(p, fmm_m2l_table(p, table.data()), m.re.data(), m.im.data(), m.S, -9.0, 7.0,
          parent.S, parent.re.data(), parent.im.data());
  for (int q = 0; q < 4; ++q) {
    const double cx = q & 1 ? 0.5 : -0.5, cy = q & 2 ? 0.5 : -0.5;
    Expansion child(p, cx, cy, 0.5 * std::sqrt(2.0));
    fmm_l2l(p, fmm_l2l_table(p, table.data()), parent.re.data(), parent.im.data(), parent.S, cx,
            cy, child.S, child.re.data(), child.im.data());
    for (int k = 0; k < 8; ++k) {
      const C z = point_on_circle(C(cx, cy), 0.6, k, 8);
      const Derivatives a = l2p(child, z), b = l2p(parent, z);
      EXPECT_LT(rel(a.f, b.f), 1e-13);
      EXPECT_LT(rel(a.d1, b.d1), 1e-13);
      EXPECT_LT(rel(a.d2, b.d2), 1e-12);
    }
  }
}

TEST(SHOAL_TEST_SUITE, fmm_error_bound_holds_in_its_worst_geometry) {
  // One source on the rim of its box, the target on the rim of its own, facing each other, the
  // boxes as close as the separation criterion lets them be: P2M, M2L and L2P against the exact
  // c / (z - z_j)^2 and -2 c / (z - z_j)^3, relative to each, within fmm_error_bound.
  for (const double theta : {0.3, 0.5}) {
    for (const int p : {6, 12, 20}) {
      const std::vector<double> table = binomials(p);
      for (const double split : {0.0, 0.5, 1.0}) {  // how theta d shares between R_A and R_B
        // R_B / (d - R_A) = theta and R_A / (d - R_B) <= theta with d = 1
        const double y = split * theta / (1 + theta);  // R_A
        const double x = theta * (1 - y);              // R_B
        Sources s;
        s.x = {x};
        s.y = {0.0};
        s.c_re = {0.6};
        s.c_im = {-0.8};
        const Expansion m = p2m(s, p, 0.0, 0.0, std::max(x, 1e-3));
        Expansion local(p, 1.0, 0.0, std::max(y, 1e-3));
        fmm_m2l(p, fmm_m2l_table(p, table.data()), m.re.data(), m.im.data(), m.S, 1.0, 0.0,
                local.S, local.re.data(), local.im.data());
        const C z(1.0 - y, 0.0);
        const Derivatives a = l2p(local, z), b = direct_phi(s, z);
        EXPECT_LE(rel(a.d1, b.d1), fmm_error_bound(p, theta, 1))
            << "theta " << theta << " p " << p << " split " << split;
        EXPECT_LE(rel(a.d2, b.d2), fmm_error_bound(p, theta, 2))
            << "theta " << theta << " p " << p << " split " << split;
      }
    }
  }
  // The bound's order (any theta but the calibrated one) grows as the tolerance falls, and the
  // calibrated order reaches 1e-13.
  EXPECT_LT(fmm_order_for(1e-6, 0.4), fmm_order_for(1e-10, 0.4));
  EXPECT_LT(fmm_order_for(1e-10, 0.4), fmm_order_for(1e-13, 0.4));
  EXPECT_GT(fmm_order_for(1e-13, fmm_default_theta(1e-13)), 0);
}

// Sorts (key, index) pairs by radix_sort_pairs (high_first: radix_sort_pairs_high_first) and
// counts the places where the result differs from std::stable_sort's.
int radix_sort_errors(const std::vector<std::uint64_t>& keys, bool high_first) {
  const int n = int(keys.size());
  Kokkos::View<std::uint64_t*, Memory> k("k", n), kt("kt", n);
  Kokkos::View<int*, Memory> v("v", n), vt("vt", n), hist("h", 256 * (n / radix_sort_chunk + 1));
  auto hk = Kokkos::create_mirror_view(k);
  auto hv = Kokkos::create_mirror_view(v);
  for (int i = 0; i < n; ++i) {
    hk(i) = keys[i];
    hv(i) = i;
  }
  Kokkos::deep_copy(k, hk);
  Kokkos::deep_copy(v, hv);
  if (high_first) {
    radix_sort_pairs_high_first<Space, Memory>(Space(), n, 60, k, v, kt, vt, hist);
  } else {
    radix_sort_pairs<Space, Memory>(Space(), n, 60, k, v, kt, vt, hist);
  }
  Kokkos::deep_copy(hk, k);
  Kokkos::deep_copy(hv, v);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return keys[a] < keys[b]; });
  int wrong = 0;
  for (int i = 0; i < n; ++i) wrong += hv(i) != order[i] || hk(i) != keys[order[i]];
  return wrong;
}

TEST(SHOAL_TEST_SUITE, radix_sort_is_a_stable_sort) {
  const int n = 10000;
  const std::uint64_t bits60 = (std::uint64_t(1) << 60) - 1;
  std::mt19937_64 gen(4);
  // spread keys with one long run of ties (the high-first sort's fallback to every pass)
  std::vector<std::uint64_t> tied(n);
  for (auto& k : tied) k = gen() & bits60 & ~std::uint64_t(0xFF0);
  for (int i = 0; i < n; i += 7) tied[i] = tied[0];
  // keys in clusters: 1500 values of the high 32 bits, each with low bits of its own or a tie
  // (the insertion sort of short runs)
  std::vector<std::uint64_t> clustered(n);
  std::vector<std::uint64_t> heads(1500);
  for (auto& h : heads) h = gen() & ((std::uint64_t(1) << 32) - 1);
  for (auto& k : clustered) {
    const std::uint64_t low = gen() % 4 == 0 ? 5 : gen() & ((std::uint64_t(1) << 28) - 1);
    k = (heads[gen() % heads.size()] << 28) | low;
  }
  std::vector<std::uint64_t> spread(n);
  for (auto& k : spread) k = gen() & bits60;
  for (const bool high_first : {false, true}) {
    SCOPED_TRACE(high_first ? "radix_sort_pairs_high_first" : "radix_sort_pairs");
    EXPECT_EQ(radix_sort_errors(tied, high_first), 0);
    EXPECT_EQ(radix_sort_errors(clustered, high_first), 0);
    EXPECT_EQ(radix_sort_errors(spread, high_first), 0);
  }
}

// ---- the whole method against the direct sum ----

struct HostField {
  std::vector<double> u, v, dw_re, dw_im;
};

HostField fmm_field(const Sources& s, FmmParameters params,
                    FmmEvaluation evaluation = FmmEvaluation::automatic,
                    FmmStatistics* stats = nullptr) {
  auto x = device_copy(s.x), y = device_copy(s.y), cr = device_copy(s.c_re),
       ci = device_copy(s.c_im);
  FlowField<Memory> out(s.size());
  FmmFlow<Space> fmm(params);
  fmm.set_evaluation(evaluation);
  fmm.compute(Space(), x, y, cr, ci, out);
  Space().fence();
  if (stats) *stats = fmm.statistics();
  return {host_copy(out.u), host_copy(out.v), host_copy(out.dw_re), host_copy(out.dw_im)};
}

HostField direct_field(const Sources& s) {
  auto x = device_copy(s.x), y = device_copy(s.y), cr = device_copy(s.c_re),
       ci = device_copy(s.c_im);
  FlowField<Memory> out(s.size());
  direct_flow<Space, Memory>(Space(), x, y, cr, ci, out);
  Space().fence();
  return {host_copy(out.u), host_copy(out.v), host_copy(out.dw_re), host_copy(out.dw_im)};
}

/// U and w' at some targets by a direct sum on the host (the self term excluded), in plain
/// doubles as in accumulate_dipole.
struct Reference {
  std::vector<int> targets;
  std::vector<C> U, dw;
};
Reference reference(const Sources& s, const std::vector<int>& targets) {
  Reference r{targets, {}, {}};
  for (const int i : targets) {
    double w_re = 0, w_im = 0, w3_re = 0, w3_im = 0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      accumulate_dipole(s.x[i] - s.x[j], s.y[i] - s.y[j], s.c_re[j], s.c_im[j], w_re, w_im, w3_re,
                        w3_im);
    }
    r.U.emplace_back(w_re, -w_im);
    r.dw.emplace_back(-2 * w3_re, -2 * w3_im);
  }
  return r;
}

/// max |dU| / max |U| and max |dw'| / max |w'| over the reference's targets.
struct Errors {
  double U, dw;
};
Errors errors(const HostField& f, const Reference& r) {
  double eu = 0, mu = 0, ed = 0, md = 0;
  for (std::size_t k = 0; k < r.targets.size(); ++k) {
    const int i = r.targets[k];
    eu = std::max(eu, std::abs(C(f.u[i], f.v[i]) - r.U[k]));
    mu = std::max(mu, std::abs(r.U[k]));
    ed = std::max(ed, std::abs(C(f.dw_re[i], f.dw_im[i]) - r.dw[k]));
    md = std::max(md, std::abs(r.dw[k]));
  }
  return {eu / mu, ed / md};
}

std::vector<int> every_target(std::size_t n) {
  std::vector<int> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = int(i);
  return t;
}

std::vector<int> some_targets(std::size_t n, int count, unsigned seed) {
  if (int(n) <= count) return every_target(n);
  std::mt19937_64 gen(seed);
  std::vector<int> t;
  for (int k = 0; k < count; ++k) t.push_back(int(gen() % n));
  return t;
}

/// The three schools of the issue: a uniform disc of density 1; two discs 10^4 radii apart;
/// a strongly clustered school (clumps whose widths span five decades).
Sources uniform_disc(int n, unsigned seed) {
  return sources_in_disc(n, 0.0, 0.0, std::sqrt(n / fmm_pi), seed);
}
Sources distant_clusters(int n, unsigned seed) {
  const double r = std::sqrt(n / 2 / fmm_pi);
  Sources s = sources_in_disc(n / 2, 0.0, 0.0, r, seed);
  append(s, sources_in_disc(n - n / 2, 1e4 * r, -3e3 * r, r, seed + 1));
  return s;
}
Sources clustered_school(int n, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int clumps = 1 + n / 200;
  Sources s;
  for (int c = 0; c < clumps; ++c) {
    const int m = c + 1 < clumps ? n / clumps : n - (clumps - 1) * (n / clumps);
    const double cx = 300 * unit(gen), cy = 300 * unit(gen);
    const double width = std::pow(10.0, -3 + 5 * unit(gen));  // 1e-3 ... 1e2
    append(s, sources_in_disc(m, cx, cy, width * std::sqrt(double(m)), seed + 7 * c));
  }
  return s;
}

/// The FMM at each tolerance against the reference at the given targets.
void expect_within(const Sources& s, const std::vector<int>& targets, const std::string& what) {
  const Reference r = reference(s, targets);
  for (const double tol : {1e-6, 1e-10, 1e-13}) {
    const Errors e = errors(fmm_field(s, FmmParameters{tol}), r);
    EXPECT_LE(e.U, tol) << what << ", N = " << s.size() << ", tol " << tol;
    EXPECT_LE(e.dw, tol) << what << ", N = " << s.size() << ", tol " << tol;
  }
}

TEST(SHOAL_TEST_SUITE, fmm_matches_the_direct_sum_on_the_three_schools) {
  for (const int n : {10, 100, 1000, 4000}) {
    expect_within(uniform_disc(n, 1 + n), every_target(n), "uniform disc");
    expect_within(distant_clusters(n, 2 + n), every_target(n), "distant clusters");
    expect_within(clustered_school(n, 3 + n), every_target(n), "clustered school");
  }
}

/// A piece of a run's school: the 2,000 fish nearest the centre of a run of 10^4 at T = 20
/// (tests/data/school_N2000_T20.txt, "x y theta" a line), its dipoles with I_f = 0.01. Its fish
/// keep their distances, so the far field weighs more than in a uniform disc: the worst case of
/// fmm_calibrated_error.
Sources run_school() {
  std::ifstream in(data_file("school_N2000_T20.txt"));
  Sources s;
  double x, y, t;
  while (in >> x >> y >> t) {
    s.x.push_back(x);
    s.y.push_back(y);
    s.c_re.push_back(0.01 / fmm_pi * std::cos(t));
    s.c_im.push_back(0.01 / fmm_pi * std::sin(t));
  }
  return s;
}

/// What --flow-tol bounds: over every fish, |dU_i| / A_i and |dw'_i| / B_i, A_i and B_i the sums
/// of the sizes of its terms, |c_j| / |z_i - z_j|^2 and 2 |c_j| / |z_i - z_j|^3.
struct TermSizes {
  std::vector<double> a, b;
};
TermSizes term_sizes(const Sources& s) {
  TermSizes t{std::vector<double>(s.size()), std::vector<double>(s.size())};
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t j = 0; j < s.size(); ++j) {
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], r2 = dx * dx + dy * dy;
      if (r2 == 0) continue;
      const double c = std::hypot(s.c_re[j], s.c_im[j]);
      t.a[i] += c / r2;
      t.b[i] += 2 * c / (r2 * std::sqrt(r2));
    }
  }
  return t;
}
Errors term_errors(const HostField& f, const HostField& direct, const TermSizes& t) {
  double eu = 0, ed = 0;
  for (std::size_t i = 0; i < t.a.size(); ++i) {
    eu = std::max(eu, std::hypot(f.u[i] - direct.u[i], f.v[i] - direct.v[i]) / t.a[i]);
    ed = std::max(ed,
                  std::hypot(f.dw_re[i] - direct.dw_re[i], f.dw_im[i] - direct.dw_im[i]) / t.b[i]);
  }
  return {eu, ed};
}

TEST(SHOAL_TEST_SUITE, fmm_error_lies_between_the_tolerance_and_a_thousandth_of_it) {
  // The calibrated order on four schools at every tolerance from 1e-3 to 1e-12: the error of U
  // and of w' each at most tol, and the larger of the two at least tol / 1000 (the order does
  // not buy needless precision). Calibration: the largest within tol / 3 to tol / 1.5.
  const Sources run = run_school();
  ASSERT_EQ(run.size(), 2000u);
  const std::vector<std::pair<std::string, Sources>> schools = {
      {"uniform disc", uniform_disc(1000, 21)},
      {"uniform disc", uniform_disc(4000, 22)},
      {"distant clusters", distant_clusters(4000, 23)},
      {"run's school", run}};
  for (const auto& [what, s] : schools) {
    const HostField direct = direct_field(s);
    const TermSizes sizes = term_sizes(s);
    int previous = 0;
    for (int e = 3; e <= 12; ++e) {
      const double tol = std::pow(10.0, -e);
      FmmStatistics stats;
      const Errors err = term_errors(fmm_field(s, FmmParameters{tol}, FmmEvaluation::automatic,
                                               &stats), direct, sizes);
      const std::string at = what + ", N = " + std::to_string(s.size()) + ", tol 1e-" +
                             std::to_string(e) + ", p = " + std::to_string(stats.order);
      EXPECT_LE(err.U, tol) << at;
      EXPECT_LE(err.dw, tol) << at;
      EXPECT_GE(std::max(err.U, err.dw), tol / 1000) << at;
      EXPECT_GT(stats.order, previous) << at;
      previous = stats.order;
    }
  }
}

TEST(SHOAL_TEST_SUITE, fmm_matches_the_direct_sum_up_to_two_hundred_thousand) {
  // The large N on the default space alone (the suite's time), at 400 sampled targets each.
  if (!std::is_same_v<Space, Kokkos::DefaultExecutionSpace>) GTEST_SKIP();
  for (const int n : {30000, 200000}) {
    expect_within(uniform_disc(n, 4), some_targets(n, 400, 9), "uniform disc");
    expect_within(distant_clusters(n, 5), some_targets(n, 400, 10), "distant clusters");
    expect_within(clustered_school(n, 6), some_targets(n, 400, 11), "clustered school");
  }
}

TEST(SHOAL_TEST_SUITE, fmm_agrees_with_the_backends_direct_sum_kernel) {
  // The same comparison through direct_flow (the kernel a step runs otherwise).
  const Sources s = clustered_school(3000, 12);
  const HostField a = fmm_field(s, FmmParameters{1e-10}), b = direct_field(s);
  EXPECT_LT(rel_inf_err(a.u, b.u), 1e-10);
  EXPECT_LT(rel_inf_err(a.v, b.v), 1e-10);
  EXPECT_LT(rel_inf_err(a.dw_re, b.dw_re), 1e-10);
  EXPECT_LT(rel_inf_err(a.dw_im, b.dw_im), 1e-10);
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(SHOAL_TEST_SUITE, fmm_is_bitwise_the_same_as_on_serial) {
  // Every box's and point's sums run in one thread in a fixed order: the thread count and the
  // CPU backend change nothing.
  if (!Kokkos::SpaceAccessibility<Space, Kokkos::HostSpace>::accessible) GTEST_SKIP();
  const Sources s = clustered_school(6000, 14);
  const HostField a = fmm_field(s, FmmParameters{1e-10});
  auto x = device_copy(s.x), y = device_copy(s.y), cr = device_copy(s.c_re),
       ci = device_copy(s.c_im);
  FlowField<Kokkos::HostSpace> out(s.size());
  FmmFlow<Kokkos::Serial> serial(FmmParameters{1e-10});
  serial.compute(Kokkos::Serial(), Kokkos::View<const double*, Kokkos::HostSpace>(x.data(), s.size()),
                 Kokkos::View<const double*, Kokkos::HostSpace>(y.data(), s.size()),
                 Kokkos::View<const double*, Kokkos::HostSpace>(cr.data(), s.size()),
                 Kokkos::View<const double*, Kokkos::HostSpace>(ci.data(), s.size()), out);
  EXPECT_TRUE(same_bits(a.u, host_copy(out.u)));
  EXPECT_TRUE(same_bits(a.v, host_copy(out.v)));
  EXPECT_TRUE(same_bits(a.dw_re, host_copy(out.dw_re)));
  EXPECT_TRUE(same_bits(a.dw_im, host_copy(out.dw_im)));
}

TEST(SHOAL_TEST_SUITE, fmm_evaluation_by_point_equals_by_block) {
  // The GPU's path (one thread per point) and the CPU's (blocks of targets) add the same terms.
  const Sources s = uniform_disc(4000, 15);
  const HostField a = fmm_field(s, FmmParameters{1e-10}, FmmEvaluation::by_block),
                  b = fmm_field(s, FmmParameters{1e-10}, FmmEvaluation::by_point);
  EXPECT_LT(rel_inf_err(a.u, b.u), 1e-14);
  EXPECT_LT(rel_inf_err(a.v, b.v), 1e-14);
  EXPECT_LT(rel_inf_err(a.dw_re, b.dw_re), 1e-14);
  EXPECT_LT(rel_inf_err(a.dw_im, b.dw_im), 1e-14);
}

TEST(SHOAL_TEST_SUITE, fmm_blocks_gather_near_fields_larger_than_their_buffer) {
  // Leaves of up to 1,000 of 4,000 points: each block's near sources run to thousands, gathered
  // a buffer (FmmFlow::gathered) at a time, some leaf ranges split across two fillings; the
  // blocks' sums still equal the one-thread-per-point path's.
  const Sources s = uniform_disc(4000, 15);
  FmmParameters params{1e-10};
  params.leaf_size = 1000;
  FmmStatistics stats;
  const HostField a = fmm_field(s, params, FmmEvaluation::by_block, &stats),
                  b = fmm_field(s, params, FmmEvaluation::by_point);
  ASSERT_GT(double(stats.p2p_pairs) / double(s.size()), 4.0 * FmmFlow<Space>::gathered);
  EXPECT_LT(rel_inf_err(a.u, b.u), 1e-14);
  EXPECT_LT(rel_inf_err(a.v, b.v), 1e-14);
  EXPECT_LT(rel_inf_err(a.dw_re, b.dw_re), 1e-14);
  EXPECT_LT(rel_inf_err(a.dw_im, b.dw_im), 1e-14);
}

TEST(SHOAL_TEST_SUITE, fmm_on_distant_clusters_costs_what_one_school_does) {
  // The work (M2L at p^2 each and direct pairs) of a school split into two clusters far apart
  // is that of one cohesive school of the same N, within 25 %.
  FmmStatistics one, two;
  fmm_field(uniform_disc(20000, 16), FmmParameters{1e-10}, FmmEvaluation::automatic, &one);
  fmm_field(distant_clusters(20000, 17), FmmParameters{1e-10}, FmmEvaluation::automatic, &two);
  auto work = [](const FmmStatistics& s) {
    return double(s.m2l) * (s.order + 1) * (s.order + 1) + double(s.p2p_pairs);
  };
  EXPECT_LT(work(two), 1.25 * work(one));
}

TEST(SHOAL_TEST_SUITE, fmm_handles_tiny_and_degenerate_schools) {
  // N = 1 (no flow), 2, collinear points, and many points at one Morton cell.
  for (const int n : {1, 2, 3}) {
    const Sources s = uniform_disc(n, 20 + n);
    const HostField f = fmm_field(s, FmmParameters{1e-10}), d = direct_field(s);
    EXPECT_LT(rel_inf_err(f.u, d.u), 1e-13) << n;
    EXPECT_LT(rel_inf_err(f.dw_re, d.dw_re), 1e-13) << n;
  }
  Sources line;
  for (int i = 0; i < 500; ++i) {
    line.x.push_back(0.5 * i);
    line.y.push_back(0.0);
    line.c_re.push_back(std::cos(0.1 * i));
    line.c_im.push_back(std::sin(0.1 * i));
  }
  Sources tight = line;  // plus 200 points within 1e-12 of one another, far below the grid
  for (int i = 0; i < 200; ++i) {
    tight.x.push_back(3.0 + 1e-12 * i);
    tight.y.push_back(7.0 + 1e-12 * (i % 3));
    tight.c_re.push_back(1.0);
    tight.c_im.push_back(0.0);
  }
  for (const Sources* s : {&line, &tight}) {
    const HostField f = fmm_field(*s, FmmParameters{1e-10}), d = direct_field(*s);
    EXPECT_LT(rel_inf_err(f.u, d.u), 1e-10);
    EXPECT_LT(rel_inf_err(f.v, d.v), 1e-10);
    EXPECT_LT(rel_inf_err(f.dw_re, d.dw_re), 1e-10);
    EXPECT_LT(rel_inf_err(f.dw_im, d.dw_im), 1e-10);
  }
}

TEST(SHOAL_TEST_SUITE, fmm_near_field_adds_the_direct_sums_terms) {
  // accumulate_dipole_near (P2P) and accumulate_dipole (the direct sum) guard r^2 = 0 in two
  // forms: the same bits for r^2 from 2^-968 (here from about 1e-282) to 1e12, nothing at
  // r^2 = 0.
  std::mt19937_64 gen(41);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int differ = 0;
  for (int k = 0; k < 20000; ++k) {
    const double scale = std::pow(10.0, -140 + 146 * (0.5 + 0.5 * unit(gen)));
    const double dx = scale * unit(gen), dy = scale * unit(gen);
    double a[4] = {0.1, -0.2, 0.3, 0.4}, b[4] = {0.1, -0.2, 0.3, 0.4};
    accumulate_dipole(dx, dy, 0.7, -0.3, a[0], a[1], a[2], a[3]);
    accumulate_dipole_near(dx, dy, 0.7, -0.3, b[0], b[1], b[2], b[3]);
    differ += std::memcmp(a, b, sizeof a) != 0;
  }
  EXPECT_EQ(differ, 0);
  double w[4] = {0.5, 0.25, -1.0, 2.0};
  accumulate_dipole_near(0.0, 0.0, 0.7, -0.3, w[0], w[1], w[2], w[3]);
  EXPECT_EQ(w[0], 0.5);
  EXPECT_EQ(w[1], 0.25);
  EXPECT_EQ(w[2], -1.0);
  EXPECT_EQ(w[3], 2.0);
}

TEST(SHOAL_TEST_SUITE, fmm_drops_coincident_fish_as_the_direct_sum_does) {
  // Fish at one position (twice, and three times) add nothing to one another, in the FMM's near
  // field as in the direct sum: the same finite field, to rounding.
  Sources s = uniform_disc(600, 42);
  for (const int i : {3, 3, 17, 250}) {
    s.x.push_back(s.x[i]);
    s.y.push_back(s.y[i]);
    s.c_re.push_back(-s.c_im[i]);
    s.c_im.push_back(s.c_re[i]);
  }
  const HostField f = fmm_field(s, FmmParameters{1e-10}), d = direct_field(s);
  int finite = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    finite += std::isfinite(f.u[i]) && std::isfinite(f.v[i]) && std::isfinite(f.dw_re[i]) &&
              std::isfinite(f.dw_im[i]);
  }
  EXPECT_EQ(finite, int(s.size()));
  EXPECT_LT(rel_inf_err(f.u, d.u), 1e-13);
  EXPECT_LT(rel_inf_err(f.v, d.v), 1e-13);
  EXPECT_LT(rel_inf_err(f.dw_re, d.dw_re), 1e-13);
  EXPECT_LT(rel_inf_err(f.dw_im, d.dw_im), 1e-13);
}

TEST(SHOAL_TEST_SUITE, simulation_with_the_fmm_follows_the_direct_sum) {
  // 100 steps at N = 2000: the FMM's error (1e-10 and far below it in fact) stays below 1e-8
  // in every position.
  const HostState initial = disk_initial_state(2000, 31);
  Simulation<Space> direct(Space(), ModelParameters{}, 31, initial, FlowMethod{FlowMethod::direct});
  Simulation<Space> fmm(Space(), ModelParameters{}, 31, initial, FlowMethod{FlowMethod::fmm});
  EXPECT_FALSE(direct.uses_fmm());
  EXPECT_TRUE(fmm.uses_fmm());
  for (int s = 0; s < 100; ++s) {
    direct.step();
    fmm.step();
  }
  const HostState a = direct.state(), b = fmm.state();
  double worst = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
  }
  EXPECT_LE(worst, 1e-8);
  // auto: the direct sum below the crossover, the FMM from it on
  EXPECT_FALSE(FlowMethod{FlowMethod::automatic}.uses_fmm(fmm_auto_crossover - 1));
  EXPECT_TRUE(FlowMethod{FlowMethod::automatic}.uses_fmm(fmm_auto_crossover));
}

}  // namespace
}  // namespace shoal::test
