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

/// How the points' sums run: by blocks of a leaf's points, vectorised over the targets (CPUs), or
/// one thread per point (GPUs). They differ only in rounding.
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
/// fmm_calibrated_error was measured at, for every tolerance. The leaf size follows the order:
/// the near field (L2P + P2P, about leaf_size pairs a point) against the far (M2L, about p^2 a
/// box), measured with perf/shoal_bench's flow_fmm_leaf on Serial and OpenMP; the calibration's
/// errors are those of these leaves (smaller leaves move more of the sum to M2L: a larger
/// error at one order). A backend whose balance differs (a GPU) passes its own leaf_size.
inline double fmm_default_theta(double /*tolerance*/) { return fmm_calibrated_theta; }
/// host: a CPU backend; elsewhere (not measured yet) the calibration's leaves of 64 throughout.
inline int fmm_leaf_size_for(int order, bool host = true) {
  return host && order <= 12 ? 32 : 64;
}
inline int fmm_default_leaf_size(double tolerance) {
  const int order = fmm_order_for(tolerance, fmm_default_theta(tolerance));
  return fmm_leaf_size_for(order < 0 ? fmm_calibrated_orders : order);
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

  /// Targets per block of the blocked evaluation, and per SIMD pass within a block.
  static constexpr int block = 64, lanes = 8;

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
  radix_sort_pairs<ExecutionSpace, memory_space>(space, n, 2 * fmm_levels, codes_, index_,
                                                 codes_tmp_, index_tmp_, histogram_);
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

template <class ExecutionSpace>
void FmmFlow<ExecutionSpace>::build_lists(ExecutionSpace const& space) {
  space.fence();
  const int boxes = boxes_;
  auto sub = [&](auto v) { return Kokkos::subview(v, Kokkos::make_pair(0, boxes)); };
  auto h_begin = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(begin_));
  auto h_end = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(end_));
  auto h_cb = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(child_begin_));
  auto h_cc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(child_count_));
  auto h_cx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(cx_));
  auto h_cy = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(cy_));
  auto h_r = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sub(radius_));

  const double theta = theta_;
  // Two leaves that pass the criterion still interact directly when that is cheaper than M2L.
  const double direct_below = 0.25 * double(order_ + 1) * double(order_ + 1);
  using Pairs = std::vector<std::pair<int, int>>;  // (target, source)
  // One step of the dual traversal of (a, b): a == b is a box with itself. Interactions go to
  // m2l and p2p (both ways), the pairs still to visit to `more`.
  auto visit = [&](int a, int b, Pairs& m2l, Pairs& p2p, auto&& more) {
    if (a == b) {
      if (h_cc(a) == 0) {
        p2p.emplace_back(a, a);
      } else {
        const int c0 = h_cb(a), c1 = h_cb(a) + h_cc(a);
        for (int i = c0; i < c1; ++i) {
          more(i, i);
          for (int j = i + 1; j < c1; ++j) more(i, j);
        }
      }
      return;
    }
    const bool leaf_a = h_cc(a) == 0, leaf_b = h_cc(b) == 0;
    const double dx = h_cx(a) - h_cx(b), dy = h_cy(a) - h_cy(b);
    const double d = std::sqrt(dx * dx + dy * dy);
    const double ra = h_r(a), rb = h_r(b);
    if (d > ra + rb && rb <= theta * (d - ra) && ra <= theta * (d - rb)) {
      const double pairs = double(h_end(a) - h_begin(a)) * double(h_end(b) - h_begin(b));
      Pairs& list = leaf_a && leaf_b && pairs < direct_below ? p2p : m2l;
      list.emplace_back(a, b);
      list.emplace_back(b, a);
    } else if (leaf_a && leaf_b) {
      p2p.emplace_back(a, b);
      p2p.emplace_back(b, a);
    } else if (leaf_b || (!leaf_a && ra >= rb)) {
      for (int i = h_cb(a); i < h_cb(a) + h_cc(a); ++i) more(i, b);
    } else {
      for (int j = h_cb(b); j < h_cb(b) + h_cc(b); ++j) more(a, j);
    }
  };
  // Breadth first on this thread until there are enough pairs to share out, then each pair's
  // subtree depth first on a host thread of its own into its own lists, joined in pair order:
  // the lists do not depend on the number of threads.
  Pairs m2l, p2p;
  std::deque<std::pair<int, int>> queue{{0, 0}};
  const std::size_t enough = 256;  // a constant: the lists must not depend on the thread count
  while (!queue.empty() && queue.size() < enough) {
    const auto [a, b] = queue.front();
    queue.pop_front();
    visit(a, b, m2l, p2p, [&](int i, int j) { queue.emplace_back(i, j); });
  }
  const std::vector<std::pair<int, int>> tasks(queue.begin(), queue.end());
  const int task_count = int(tasks.size());
  std::vector<Pairs> task_m2l(task_count), task_p2p(task_count);
  Kokkos::parallel_for(
      "shoal::fmm::traversal",
      Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace, Kokkos::Schedule<Kokkos::Dynamic>>(
          0, task_count),
      [&](const int t) {
        std::vector<std::pair<int, int>> stack{tasks[t]};
        std::vector<std::pair<int, int>> children;
        while (!stack.empty()) {
          const auto [a, b] = stack.back();
          stack.pop_back();
          children.clear();
          visit(a, b, task_m2l[t], task_p2p[t], [&](int i, int j) { children.emplace_back(i, j); });
          stack.insert(stack.end(), children.rbegin(), children.rend());  // visit in order
        }
      });
  Kokkos::DefaultHostExecutionSpace().fence();
  for (int t = 0; t < task_count; ++t) {
    m2l.insert(m2l.end(), task_m2l[t].begin(), task_m2l[t].end());
    p2p.insert(p2p.end(), task_p2p[t].begin(), task_p2p[t].end());
  }

  // CSR by target, each target's sources in the order the traversal found them.
  auto to_csr = [&](const std::vector<std::pair<int, int>>& pairs, View<int>& offsets,
                    View<int>& sources, const char* label) {
    Kokkos::View<int*, Kokkos::HostSpace> h_off("shoal::fmm::offsets_host", boxes + 1);
    Kokkos::View<int*, Kokkos::HostSpace> h_src(
        Kokkos::view_alloc(Kokkos::WithoutInitializing, "shoal::fmm::sources_host"),
        pairs.size());
    for (const auto& pr : pairs) ++h_off(pr.first + 1);
    for (int i = 0; i < boxes; ++i) h_off(i + 1) += h_off(i);
    std::vector<int> fill(h_off.data(), h_off.data() + boxes);
    for (const auto& pr : pairs) h_src(fill[pr.first]++) = pr.second;
    ensure(offsets, std::size_t(boxes) + 1, label);
    ensure(sources, std::max<std::size_t>(pairs.size(), 1), label);
    Kokkos::deep_copy(space, Kokkos::subview(offsets, Kokkos::make_pair(0, boxes + 1)), h_off);
    Kokkos::deep_copy(space, Kokkos::subview(sources, Kokkos::make_pair(std::size_t(0),
                                                                        pairs.size())),
                      h_src);
    space.fence();  // the host Views go out of scope
  };
  to_csr(m2l, m2l_offsets_, m2l_sources_, "shoal::fmm::m2l");
  to_csr(p2p, p2p_offsets_, p2p_sources_, "shoal::fmm::p2p");

  // The blocked evaluation's work items: each leaf's points, block at a time.
  std::vector<int> block_leaf, block_first;
  for (int i = 0; i < boxes; ++i) {
    if (h_cc(i) != 0) continue;
    for (int j = h_begin(i); j < h_end(i); j += block) {
      block_leaf.push_back(i);
      block_first.push_back(j);
    }
  }
  blocks_ = int(block_leaf.size());
  ensure(block_leaf_, block_leaf.size(), "shoal::fmm::block_leaf");
  ensure(block_first_, block_first.size(), "shoal::fmm::block_first");
  Kokkos::deep_copy(space, Kokkos::subview(block_leaf_, Kokkos::make_pair(0, blocks_)),
                    Kokkos::View<const int*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>>(
                        block_leaf.data(), block_leaf.size()));
  Kokkos::deep_copy(space, Kokkos::subview(block_first_, Kokkos::make_pair(0, blocks_)),
                    Kokkos::View<const int*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>>(
                        block_first.data(), block_first.size()));
  space.fence();

  stats_ = FmmStatistics{};
  stats_.order = order_;
  stats_.theta = theta_;
  stats_.leaf_size = leaf_size_;
  stats_.boxes = boxes;
  stats_.depth = int(depth_start_.size()) - 2;
  for (int i = 0; i < boxes; ++i) stats_.leaves += h_cc(i) == 0;
  stats_.m2l = std::int64_t(m2l.size());
  for (const auto& pr : p2p) {
    stats_.p2p_pairs += std::int64_t(h_end(pr.first) - h_begin(pr.first)) *
                        std::int64_t(h_end(pr.second) - h_begin(pr.second));
  }
}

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
              fmm_m2m(p, binom.data(), a_re, a_re + P1, scale(c), cx(c) - cx(box),
                      cy(c) - cy(box), scale(box), m_re, m_im);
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
        const double* table = binom.data() + P1 * P1;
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
          fmm_l2l(p, binom.data(), q_re, q_re + P1, scale(pa), cx(box) - cx(pa),
                  cy(box) - cy(pa), scale(box), l_re, l_re + P1);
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
  const bool by_block =
      evaluation_ == FmmEvaluation::by_block ||
      (evaluation_ == FmmEvaluation::automatic &&
       Kokkos::SpaceAccessibility<ExecutionSpace, Kokkos::HostSpace>::accessible);
  if (by_block) {
    // A block of one leaf's targets in local arrays; each source is broadcast against all of
    // them (vectorised over the targets), so every target sums its sources one by one in list
    // order.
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
          // Lanes of 8 targets (the last ones repeat target 0 and are dropped), held in
          // registers while every source passes.
          for (int t0 = 0; t0 < count; t0 += lanes) {
            double tx[lanes], ty[lanes], a[lanes], bb[lanes], c[lanes], d[lanes];
            for (int t = 0; t < lanes; ++t) {
              const int i = first + (t0 + t < count ? t0 + t : 0);
              tx[t] = px[i];
              ty[t] = py[i];
              a[t] = bb[t] = c[t] = d[t] = 0.0;
            }
            for (int s = p2p_off(leaf); s < p2p_off(leaf + 1); ++s) {
              const int src = p2p_src(s);
              for (int j = b(src); j < e(src); ++j) {
                const double sx = px[j], sy = py[j], sr = pr[j], si = pi[j];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
                for (int t = 0; t < lanes; ++t) {
                  accumulate_dipole_near(tx[t] - sx, ty[t] - sy, sr, si, a[t], bb[t], c[t], d[t]);
                }
              }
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
              u(k) = a[t] - r1 * inv_S;
              v(k) = -(bb[t] - i1 * inv_S);
              dw_re(k) = -2.0 * c[t] - h2r[t] * inv_S * inv_S;
              dw_im(k) = -2.0 * d[t] - h2i[t] * inv_S * inv_S;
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
