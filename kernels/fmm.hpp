#pragma once
// A fast multipole method for the dipole flow (MODEL.md §2 and §3): one complex FMM for the
// Cauchy sum Phi(z) = sum_j c_j / (z - z_j) gives w = -Phi' and w' = -Phi''. It fills the same
// FlowField as direct_flow.
//
// One evaluation, top to bottom:
//   1. Morton codes of the positions in their bounding square, radix sort (kernels/fmm_tree.hpp)
//   2. the compressed adaptive quadtree, breadth first: a box splits while it holds more than
//      leaf_size points; each box's tight radius R (its points' largest distance from its centre)
//   3. the interaction lists, on the host, by a dual tree traversal: boxes A and B interact by
//      M2L where max(R_B / (d - R_A), R_A / (d - R_B)) <= theta, d = |c_A - c_B|; two leaves
//      that fail it by direct sums (P2P); otherwise the larger box opens. Distant clusters meet high in the tree, so a school split
//      into clusters costs about what one cohesive school of the same N does.
//   4. upward pass (P2M at leaves, M2M), M2L, downward pass (L2L), then per point L2P + P2P.
// Every box's and every point's sums run in one thread in a fixed order and nothing is summed
// by atomics, so the result does not depend on the number of threads.
// The order p follows from the tolerance through fmm_order_for's calibration, and the leaf size
// from p (kernels/fmm_operators.hpp, fmm_leaf_size_for).
#include <cmath>
#include <cstdint>
#include <deque>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/flow.hpp"
#include "kernels/fmm_operators.hpp"
#include "kernels/fmm_tree.hpp"

namespace shoal {

/// \brief The choices of an FMM evaluation: the order follows from the tolerance and theta.
struct FmmParameters {
  double tolerance = 1e-10;  // on the error of each fish's U and w', relative to the size of its
                             // terms (fmm_calibrated_error)
  int leaf_size = 0;         // most points in a leaf; 0: chosen for the tolerance
  double theta = 0.0;        // separation: R_B <= theta (d - R_A) and R_A <= theta (d - R_B);
                             // 0: chosen for the tolerance
  int order = 0;             // the expansions' order p; 0: chosen for the tolerance
};

/// How the points' sums run: by blocks of a leaf's points, each point's near sources gathered and
/// vectorised over (CPUs), or one thread per point (GPUs). They differ only in rounding.
enum class FmmEvaluation { automatic, by_block, by_point };

/// What the last evaluation did (for tests and benchmarks).
struct FmmStatistics {
  int order = 0, leaf_size = 0, boxes = 0, leaves = 0, depth = 0;
  double theta = 0;
  std::int64_t m2l = 0, p2p_pairs = 0;
  // seconds: sort (codes, radix sort, gather), tree (boxes, radii), lists (host traversal and
  // copies), upward (P2M, M2M), m2l, downward (L2L), evaluate (L2P + P2P)
  double sort = 0, tree = 0, lists = 0, upward = 0, m2l_seconds = 0, downward = 0, evaluate = 0;
};

/// The theta and leaf size chosen where FmmParameters leaves them at 0. Theta is the one that
/// fmm_calibrated_error was measured at, for every tolerance. The leaf size balances the near
/// field (L2P + P2P, about leaf_size pairs a point) against the far (M2L, about p^2 a box):
/// perf/shoal_bench's flow_fmm_leaf (docs/performance.md's leaf table), at every order from 8 to
/// 44 and 10^4 and 10^5 fish: the cost is nearly flat from 48 to 128, and 64 stays closest to
/// each order's fastest on Serial and OpenMP alike (a few per cent on average), so it is one size
/// for every order; both host backends take it, so that they sum alike. The calibration's errors
/// are those of these leaves (smaller leaves move more of the sum to M2L: a larger error at one
/// order). A GPU has a size of its own, the host's until it is measured there.
inline double fmm_default_theta(double /*tolerance*/) { return fmm_calibrated_theta; }
constexpr int fmm_host_leaf_size = 64;
constexpr int fmm_device_leaf_size = 64;
/// host: a CPU backend.
inline int fmm_leaf_size_for(int /*order*/, bool host = true) {
  return host ? fmm_host_leaf_size : fmm_device_leaf_size;
}

/// \brief The FMM on one execution space. Holds its workspace between evaluations.
template <class ExecutionSpace>
class FmmFlow {
 public:
  using memory_space = typename ExecutionSpace::memory_space;
  template <class T>
  using View = Kokkos::View<T*, memory_space>;

  explicit FmmFlow(FmmParameters parameters = {}) {
    if (!(parameters.tolerance > 0) || !std::isfinite(parameters.tolerance)) {
      throw std::invalid_argument("FMM tolerance must be positive and finite");
    }
    tolerance_ = parameters.tolerance;
    theta_ = parameters.theta > 0 ? parameters.theta : fmm_default_theta(tolerance_);
    if (!(theta_ < 1)) throw std::invalid_argument("FMM theta must lie in (0, 1)");
    if (parameters.order > fmm_max_order || parameters.order < 0) {
      throw std::invalid_argument("FMM order must lie in [1, " + std::to_string(fmm_max_order) +
                                  "]");
    }
    order_ = parameters.order > 0 ? parameters.order : fmm_order_for(tolerance_, theta_);
    if (order_ < 0) {
      std::ostringstream message;
      message << "FMM tolerance " << tolerance_ << " is below what the FMM reaches at theta "
              << theta_;
      if (theta_ == fmm_calibrated_theta) {
        message << " (" << fmm_calibration_margin * fmm_calibrated_error(fmm_calibrated_orders)
                << ", round-off)";
      }
      throw std::invalid_argument(message.str());
    }
    constexpr bool host = Kokkos::SpaceAccessibility<ExecutionSpace, Kokkos::HostSpace>::accessible;
    leaf_size_ = parameters.leaf_size > 0 ? parameters.leaf_size : fmm_leaf_size_for(order_, host);
    auto table = Kokkos::View<double*, Kokkos::HostSpace>("shoal::fmm::binomials_host",
                                                          fmm_binomials_size(order_));
    fill_fmm_binomials(order_, table);
    binomials_ = View<double>("shoal::fmm::binomials", fmm_binomials_size(order_));
    Kokkos::deep_copy(binomials_, table);
  }

  int order() const { return order_; }
  double theta() const { return theta_; }
  int leaf_size() const { return leaf_size_; }
  const FmmStatistics& statistics() const { return stats_; }
  void set_evaluation(FmmEvaluation e) { evaluation_ = e; }
  /// The bytes its workspace holds now (sorted points, tree, lists, expansions).
  std::size_t workspace_bytes() const {
    std::size_t bytes = 0;
    auto add = [&](const auto& v) { bytes += v.span() * sizeof(typename std::decay_t<decltype(v)>::value_type); };
    add(binomials_), add(codes_), add(codes_tmp_), add(index_), add(index_tmp_), add(histogram_);
    add(xs_), add(ys_), add(cr_), add(ci_), add(leaf_of_), add(begin_), add(end_), add(parent_);
    add(child_begin_), add(child_count_), add(cx_), add(cy_), add(scale_), add(radius_);
    add(m2l_offsets_), add(m2l_sources_), add(p2p_offsets_), add(p2p_sources_);
    add(block_leaf_), add(block_first_), add(multipole_), add(local_);
    return bytes;
  }

  /// Targets per block of the blocked evaluation, its SIMD lanes, and the near sources it
  /// gathers at a time.
  static constexpr int block = 64, lanes = 8, gathered = 512;

  /// The flow of the dipoles c at (x, y), into out (same layout as direct_flow).
  void compute(ExecutionSpace const& space, View<const double> x, View<const double> y,
               View<const double> c_re, View<const double> c_im,
               FlowField<memory_space> const& out);

  // The phases of compute(). Public only because nvcc refuses extended (device) lambdas inside
  // private or protected member functions; they are not meant to be called on their own.
  void sort_points(ExecutionSpace const& space, View<const double> x, View<const double> y,
                   View<const double> c_re, View<const double> c_im, double lo_x, double lo_y,
                   double size);
  void build_tree(ExecutionSpace const& space, double lo_x, double lo_y, double size);
  void build_lists(ExecutionSpace const& space);
  void evaluate(ExecutionSpace const& space, FlowField<memory_space> const& out);

 private:
  template <class T>
  static void ensure(View<T>& v, std::size_t n, const char* label) {
    if (v.extent(0) < n) {
      v = View<T>(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)), n);
    }
  }
  template <class T>
  static void grow(View<T>& v, std::size_t n) {  // keeps the contents
    if (v.extent(0) < n) Kokkos::resize(v, std::max(n, 2 * v.extent(0)));
  }

  double tolerance_ = 0, theta_ = 0;
  int order_ = 0, leaf_size_ = 0;
  int n_ = 0, boxes_ = 0, blocks_ = 0;
  FmmEvaluation evaluation_ = FmmEvaluation::automatic;
  std::vector<int> depth_start_;  // boxes of depth d are [depth_start_[d], depth_start_[d+1])
  FmmStatistics stats_;

  View<double> binomials_;
  // the points in Morton order: index into the caller's arrays, positions and strengths
  View<std::uint64_t> codes_, codes_tmp_;
  View<int> index_, index_tmp_, histogram_;
  View<double> xs_, ys_, cr_, ci_;
  View<int> leaf_of_;
  // boxes
  View<int> begin_, end_, parent_, child_begin_, child_count_;
  View<double> cx_, cy_, scale_, radius_;
  // interaction lists (CSR over boxes) and the expansions (2 (p+1) doubles per box)
  View<int> m2l_offsets_, m2l_sources_, p2p_offsets_, p2p_sources_;
  View<int> block_leaf_, block_first_;  // the blocked evaluation's work: (leaf, first point)
  View<double> multipole_, local_;
  // the traversal's tasks' lists (target, source), on the host
  std::vector<std::vector<std::pair<int, int>>> task_m2l_, task_p2p_;
};

template <class ExecutionSpace>
void FmmFlow<ExecutionSpace>::compute(ExecutionSpace const& space, View<const double> x,
                                      View<const double> y, View<const double> c_re,
                                      View<const double> c_im,
                                      FlowField<memory_space> const& out) {
  const int n = int(x.extent(0));
  n_ = n;
  if (n == 0) return;
  const auto bx = fmm_bounds(space, x), by = fmm_bounds(space, y);
  const int non_finite = count_non_finite<ExecutionSpace, memory_space>(space, x, y);
  double size = std::max(bx.max_val - bx.min_val, by.max_val - by.min_val);
  if (non_finite > 0 || !std::isfinite(size)) {
    // A non-finite position: the direct sum propagates it as the caller expects.
    direct_flow<ExecutionSpace, memory_space>(space, x, y, c_re, c_im, out);
    return;
  }
  if (size == 0) size = 1.0;  // one point (or all at one place)
  Kokkos::Timer timer;
  auto lap = [&](double& part) {
    space.fence();
    part = timer.seconds();
    timer.reset();
  };
  double sort = 0, tree = 0, lists = 0;
  sort_points(space, x, y, c_re, c_im, bx.min_val, by.min_val, size);
  lap(sort);
  build_tree(space, bx.min_val, by.min_val, size);
  lap(tree);
  build_lists(space);  // resets stats_
  lap(lists);
  stats_.sort = sort;
  stats_.tree = tree;
  stats_.lists = lists;
  evaluate(space, out);
}

template <class ExecutionSpace>
void FmmFlow<ExecutionSpace>::sort_points(ExecutionSpace const& space, View<const double> x,
                                          View<const double> y, View<const double> c_re,
                                          View<const double> c_im, double lo_x, double lo_y,
                                          double size) {
  const int n = n_;
  ensure(codes_, n, "shoal::fmm::codes");
  ensure(codes_tmp_, n, "shoal::fmm::codes_tmp");
  ensure(index_, n, "shoal::fmm::index");
  ensure(index_tmp_, n, "shoal::fmm::index_tmp");
  ensure(histogram_, 256 * std::size_t((n + radix_sort_chunk - 1) / radix_sort_chunk),
         "shoal::fmm::histogram");
  auto codes = codes_;
  auto index = index_;
  const double cells = double(std::uint64_t(1) << fmm_levels);
  const double to_grid = cells / size;
  const std::uint64_t top = (std::uint64_t(1) << fmm_levels) - 1;
  Kokkos::parallel_for(
      "shoal::fmm::morton", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i) {
        codes(i) = morton_code((x(i) - lo_x) * to_grid, (y(i) - lo_y) * to_grid, top);
        index(i) = i;
      });
  radix_sort_pairs_high_first<ExecutionSpace, memory_space>(space, n, 2 * fmm_levels, codes_,
                                                            index_, codes_tmp_, index_tmp_,
                                                            histogram_);
  ensure(xs_, n, "shoal::fmm::xs");
  ensure(ys_, n, "shoal::fmm::ys");
  ensure(cr_, n, "shoal::fmm::cr");
  ensure(ci_, n, "shoal::fmm::ci");
  auto xs = xs_, ys = ys_, cr = cr_, ci = ci_;
  auto sorted = index_;
  Kokkos::parallel_for(
      "shoal::fmm::gather", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i) {
        const int j = sorted(i);
        xs(i) = x(j);
        ys(i) = y(j);
        cr(i) = c_re(j);
        ci(i) = c_im(j);
      });
}

template <class ExecutionSpace>
void FmmFlow<ExecutionSpace>::build_tree(ExecutionSpace const& space, double lo_x, double lo_y,
                                         double size) {
  const int n = n_;
  const int leaf_size = leaf_size_;
  const std::size_t capacity = std::size_t(4 * (n / leaf_size) + 64);
  for (View<int>* v : {&begin_, &end_, &parent_, &child_begin_, &child_count_}) {
    if (v->extent(0) < capacity) *v = View<int>("shoal::fmm::box_int", capacity);
  }
  for (View<double>* v : {&cx_, &cy_, &scale_, &radius_}) {
    if (v->extent(0) < capacity) *v = View<double>("shoal::fmm::box_double", capacity);
  }
  {
    auto b = begin_, e = end_, p = parent_;
    Kokkos::parallel_for(
        "shoal::fmm::root", Kokkos::RangePolicy<ExecutionSpace>(space, 0, 1),
        KOKKOS_LAMBDA(const int) {
          b(0) = 0;
          e(0) = n;
          p(0) = -1;
        });
  }
  depth_start_.assign({0, 1});
  auto codes = codes_;
  while (true) {
    const int first = depth_start_[depth_start_.size() - 2];
    const int last = depth_start_.back();
    auto b = begin_, e = end_, cb = child_begin_, cc = child_count_;
    auto cx = cx_, cy = cy_, scale = scale_;
    // The boxes of this depth: their cells, and how many children each has.
    Kokkos::parallel_for(
        "shoal::fmm::boxes", Kokkos::RangePolicy<ExecutionSpace>(space, first, last),
        KOKKOS_LAMBDA(const int box) {
          const std::uint64_t a = codes(b(box)), z = codes(e(box) - 1);
          const int level = common_level(a, z);
          const std::uint64_t prefix = level == 0 ? 0 : a >> (2 * (fmm_levels - level));
          const double cell = size / double(std::uint64_t(1) << level);
          cx(box) = lo_x + (double(morton_compact(prefix)) + 0.5) * cell;
          cy(box) = lo_y + (double(morton_compact(prefix >> 1)) + 0.5) * cell;
          scale(box) = 0.7071067811865476 * cell;
          int children = 0;
          if (e(box) - b(box) > leaf_size && level < fmm_levels) {
            for (int q = quadrant(a, level); q <= quadrant(z, level); ++q) {
              // is quadrant q non-empty? binary search for its first point
              int lo = b(box), hi = e(box);
              while (lo < hi) {
                const int mid = lo + (hi - lo) / 2;
                if (quadrant(codes(mid), level) < q) lo = mid + 1; else hi = mid;
              }
              children += lo < e(box) && quadrant(codes(lo), level) == q;
            }
          }
          cc(box) = children;
        });
    int total = 0;
    const int next = last;
    Kokkos::parallel_scan(
        "shoal::fmm::child_offsets", Kokkos::RangePolicy<ExecutionSpace>(space, first, last),
        KOKKOS_LAMBDA(const int box, int& sum, const bool final) {
          if (final) cb(box) = next + sum;
          sum += cc(box);
        },
        total);
    if (total == 0) break;
    const std::size_t needed = std::size_t(last + total);
    for (View<int>* v : {&begin_, &end_, &parent_, &child_begin_, &child_count_}) grow(*v, needed);
    for (View<double>* v : {&cx_, &cy_, &scale_, &radius_}) grow(*v, needed);
    auto b2 = begin_, e2 = end_, p2 = parent_, cb2 = child_begin_, cc2 = child_count_;
    Kokkos::parallel_for(
        "shoal::fmm::children", Kokkos::RangePolicy<ExecutionSpace>(space, first, last),
        KOKKOS_LAMBDA(const int box) {
          if (cc2(box) == 0) return;
          const std::uint64_t a = codes(b2(box)), z = codes(e2(box) - 1);
          const int level = common_level(a, z);
          int child = cb2(box);
          int start = b2(box);
          for (int q = quadrant(a, level); q <= quadrant(z, level); ++q) {
            int lo = start, hi = e2(box);
            while (lo < hi) {  // the first point past quadrant q
              const int mid = lo + (hi - lo) / 2;
              if (quadrant(codes(mid), level) <= q) lo = mid + 1; else hi = mid;
            }
            if (lo > start) {
              b2(child) = start;
              e2(child) = lo;
              p2(child) = box;
              ++child;
            }
            start = lo;
          }
        });
    depth_start_.push_back(last + total);
  }
  boxes_ = depth_start_.back();
  // The tight radius of every box: its points' largest distance from its centre.
  auto b = begin_, e = end_, cc = child_count_, cb = child_begin_;
  auto cx = cx_, cy = cy_, radius = radius_;
  auto xs = xs_, ys = ys_;
  ensure(leaf_of_, n, "shoal::fmm::leaf_of");
  auto leaf_of = leaf_of_;
  Kokkos::parallel_for(
      "shoal::fmm::radii",
      Kokkos::RangePolicy<ExecutionSpace, Kokkos::Schedule<Kokkos::Dynamic>>(space, 0, boxes_),
      KOKKOS_LAMBDA(const int box) {
        double r2 = 0.0;
        const bool leaf = cc(box) == 0;
        for (int j = b(box); j < e(box); ++j) {
          const double dx = xs(j) - cx(box), dy = ys(j) - cy(box);
          const double d2 = dx * dx + dy * dy;
          r2 = d2 > r2 ? d2 : r2;
          if (leaf) leaf_of(j) = box;
        }
        radius(box) = ::sqrt(r2);
      });
  (void)cb;
}

}  // namespace shoal

// The evaluation's two longer steps, members of FmmFlow: the interaction lists (3. above) and the
// passes up, across and down the tree (4.).
#include "kernels/fmm_lists.hpp"
#include "kernels/fmm_passes.hpp"
