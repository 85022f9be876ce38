// The Delaunay repair's floating-point filters (src/neighbours/exact_predicates.hpp) against the
// exact sign, computed in 128-bit integers on integer coordinates whose products round in doubles:
// on exactly degenerate points a filter never answers, near them it answers right or not at all,
// and away from them it answers nearly always.
// This file is built with -ffp-contract=off, as the library is (the filters' error bounds assume
// every product rounded on its own).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "neighbours/exact_predicates.hpp"

namespace {

using shoal::delaunay_detail::incircle_if_sure;
using shoal::delaunay_detail::orientation_if_sure;
using Wide = __int128;

struct P {
  double x_, y_;
  double x() const { return x_; }
  double y() const { return y_; }
};

int sign(Wide v) { return v > 0 ? 1 : v < 0 ? -1 : 0; }

// The exact signs, on coordinates that are integers once multiplied by 2^shift, and whose
// determinant then fits in 127 bits (below 2^60 for orientation, 2^24 for incircle).
int exact_orientation(const P& a, const P& b, const P& c, int shift = 0) {
  auto w = [&](double v) { return Wide(std::ldexp(v, shift)); };
  const Wide ax = w(a.x_) - w(c.x_), ay = w(a.y_) - w(c.y_);
  const Wide bx = w(b.x_) - w(c.x_), by = w(b.y_) - w(c.y_);
  return sign(ax * by - ay * bx);
}

int exact_incircle(const P& a, const P& b, const P& c, const P& d) {
  const Wide adx = Wide(a.x_) - Wide(d.x_), ady = Wide(a.y_) - Wide(d.y_);
  const Wide bdx = Wide(b.x_) - Wide(d.x_), bdy = Wide(b.y_) - Wide(d.y_);
  const Wide cdx = Wide(c.x_) - Wide(d.x_), cdy = Wide(c.y_) - Wide(d.y_);
  const Wide alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy,
             clift = cdx * cdx + cdy * cdy;
  return sign(alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) +
              clift * (adx * bdy - bdx * ady));
}

// Shewchuk's figure: p on a 256 x 256 grid of doubles next to (0.5, 0.5), q = (12, 12),
// r = (24, 24), where p lies on the line qr or within a few units in the last place of it. The
// determinant is then as small as the rounding: a filter whose bound were too tight answers wrong
// here. Exactly collinear (the grid's diagonal): never sure. Far from a line: nearly always sure.
TEST(DelaunayFilters, OrientationIsRightWhenSureNextToALine) {
  const double ulp = 0x1p-53;  // of 0.5
  const P q{12, 12}, r{24, 24};
  int sure_on_line = 0, wrong = 0, sure_near = 0;
  for (int x = 0; x < 256; ++x)
    for (int y = 0; y < 256; ++y) {
      const P p{0.5 + x * ulp, 0.5 + y * ulp};
      const int exact = exact_orientation(p, q, r, 53);
      ASSERT_EQ(exact == 0, x == y);
      // Each of the three rotations (the same sign): in doubles, (q, r, p) is the one that
      // rounds to wrong signs.
      for (const int s : {orientation_if_sure(p, q, r), orientation_if_sure(q, r, p),
                          orientation_if_sure(r, p, q)}) {
        if (x == y) sure_on_line += s != 0;
        if (s != 0) {
          ++sure_near;
          wrong += s != exact;
        }
      }
    }
  EXPECT_EQ(sure_on_line, 0);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(sure_near, 0);  // some of them the filter does decide

  std::mt19937_64 rng(11);
  std::uniform_int_distribution<std::int64_t> coordinate(-(std::int64_t(1) << 49),
                                                         std::int64_t(1) << 49);
  int sure_random = 0;
  const int trials = 100000;
  for (int k = 0; k < trials; ++k) {
    const P a{double(coordinate(rng)), double(coordinate(rng))};
    const P b{double(coordinate(rng)), double(coordinate(rng))};
    const P c{double(coordinate(rng)), double(coordinate(rng))};
    if (const int s = orientation_if_sure(a, b, c); s != 0) {
      ++sure_random;
      wrong += s != exact_orientation(a, b, c);
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(sure_random, trials * 99 / 100);
}

// Four of the eight points (+-x, +-y), (+-y, +-x) around a centre: exactly cocircular, and the
// products round. Never sure there; with d nudged by one unit, right when sure.
TEST(DelaunayFilters, IncircleIsRightWhenSureAndNeverSureOnCocircularPoints) {
  std::mt19937_64 rng(12);
  auto uniform = [&](std::int64_t from, std::int64_t to) {
    return double(std::uniform_int_distribution<std::int64_t>(from, to)(rng));
  };
  std::uniform_int_distribution<int> nudge(-1, 1);
  int sure_on_circle = 0, wrong = 0, sure_nudged = 0, sure_random = 0;
  const int trials = 100000;
  for (int k = 0; k < trials; ++k) {
    const double x = uniform(1, 1 << 22), y = uniform(1, 1 << 22);
    if (x == y) continue;  // the eight points would be four
    const double cx = uniform(-(1 << 21), 1 << 21), cy = uniform(-(1 << 21), 1 << 21);
    std::vector<P> around{{x, y}, {-x, y}, {x, -y}, {-x, -y}, {y, x}, {-y, x}, {y, -x}, {-y, -x}};
    for (P& p : around) p = P{cx + p.x_, cy + p.y_};
    std::shuffle(around.begin(), around.end(), rng);
    P a = around[0], b = around[1], c = around[2];
    const P d = around[3];
    if (exact_orientation(a, b, c) < 0) std::swap(b, c);  // counter-clockwise, as a face's corners
    ASSERT_EQ(exact_incircle(a, b, c, d), 0);
    sure_on_circle += incircle_if_sure(a, b, c, d) != 0;
    const P off{d.x_ + nudge(rng), d.y_ + nudge(rng)};
    if (const int s = incircle_if_sure(a, b, c, off); s != 0) {
      ++sure_nudged;
      wrong += s != exact_incircle(a, b, c, off);
    }
    const P r{cx + uniform(-(1 << 23), 1 << 23), cy + uniform(-(1 << 23), 1 << 23)};
    if (const int s = incircle_if_sure(a, b, c, r); s != 0) {
      ++sure_random;
      wrong += s != exact_incircle(a, b, c, r);
    }
  }
  EXPECT_EQ(sure_on_circle, 0);
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(sure_nudged, 0);
  EXPECT_GT(sure_random, trials * 9 / 10);
}

TEST(DelaunayFilters, DegenerateAndTinyInputsAreLeftToTheExactTest) {
  const P o{0, 0}, e{1, 0}, f{2, 0}, g{0, 1}, h{1, 1};
  EXPECT_EQ(orientation_if_sure(o, e, f), 0);     // collinear
  EXPECT_EQ(incircle_if_sure(o, e, h, g), 0);     // cocircular (a square)
  EXPECT_EQ(orientation_if_sure(o, o, o), 0);     // all equal
  const P t1{1e-200, 0}, t2{0, 1e-200};           // products underflow: no bound holds
  EXPECT_EQ(orientation_if_sure(o, t1, t2), 0);
  EXPECT_EQ(orientation_if_sure(o, e, g), 1);     // counter-clockwise
  EXPECT_EQ(orientation_if_sure(o, g, e), -1);
  EXPECT_EQ(incircle_if_sure(o, e, g, P{0.5, 0.5}), 1);  // the centre is inside
  EXPECT_EQ(incircle_if_sure(o, e, g, P{3, 3}), -1);
}

}  // namespace
