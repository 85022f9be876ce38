// The repair's floating-point filters for its two predicates, orientation and incircle: the sign of
// the determinant computed in doubles where rounding cannot have changed it, else 0, and then the
// caller asks CGAL's exact predicate. Shewchuk's stage A of orient2d and incircle ("Adaptive
// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997).
//
// The error bounds assume that every product is rounded on its own: a file that includes this
// header must be compiled without FMA contraction (src/neighbours/CMakeLists.txt builds the whole
// library with -ffp-contract=off).
#pragma once

#include <cmath>

namespace shoal::delaunay_detail {

inline constexpr double epsilon = 0x1p-53;
inline constexpr double orient_bound = (3.0 + 16.0 * epsilon) * epsilon;
inline constexpr double incircle_bound = (10.0 + 96.0 * epsilon) * epsilon;
inline constexpr double smallest_permanent = 1e-250;  // below: underflow could break the bounds

// > 0: a, b, c counter-clockwise. Point: anything with x() and y() in doubles (CGAL's Point_2).
template <class Point>
int orientation_if_sure(const Point& a, const Point& b, const Point& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  const double bound = orient_bound * (std::abs(left) + std::abs(right));
  if (bound < smallest_permanent) return 0;
  return det > bound ? 1 : -det > bound ? -1 : 0;
}

// > 0: d inside the circle through a, b, c (counter-clockwise).
template <class Point>
int incircle_if_sure(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, alift = adx * adx + ady * ady;
  const double cdxady = cdx * ady, adxcdy = adx * cdy, blift = bdx * bdx + bdy * bdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady, clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
                     clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  const double bound = incircle_bound * permanent;
  if (bound < smallest_permanent) return 0;
  return det > bound ? 1 : -det > bound ? -1 : 0;
}

}  // namespace shoal::delaunay_detail
