#pragma once
// The FMM's interaction lists (kernels/fmm.hpp, step 3): on the host, a dual tree traversal sorts
// every pair of boxes into M2L (well separated by theta), P2P (two leaves that are not) or opened
// further; then the lists are copied to the execution space. A member of FmmFlow, included by
// kernels/fmm.hpp after the class.
#include "kernels/fmm.hpp"

namespace shoal {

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
  // The boxes' fields that the traversal reads, side by side (one cache line a box).
  struct Box {
    double cx, cy, r;
    int points, child_begin, child_count;
  };
  std::vector<Box> box(boxes);
  for (int i = 0; i < boxes; ++i) {
    box[i] = {h_cx(i), h_cy(i), h_r(i), h_end(i) - h_begin(i), h_cb(i), h_cc(i)};
  }
  // `forward`: the pairs to visit go to `more` in traversal order, else in reverse (for a stack).
  auto visit = [&](int a, int b, Pairs& m2l, Pairs& p2p, bool forward, auto&& more) {
    const Box& A = box[a];
    if (a == b) {
      if (A.child_count == 0) {
        p2p.emplace_back(a, a);
      } else {
        const int c0 = A.child_begin, c1 = A.child_begin + A.child_count;
        if (forward) {
          for (int i = c0; i < c1; ++i) {
            more(i, i);
            for (int j = i + 1; j < c1; ++j) more(i, j);
          }
        } else {
          for (int i = c1 - 1; i >= c0; --i) {
            for (int j = c1 - 1; j > i; --j) more(i, j);
            more(i, i);
          }
        }
      }
      return;
    }
    const Box& B = box[b];
    const bool leaf_a = A.child_count == 0, leaf_b = B.child_count == 0;
    const double dx = A.cx - B.cx, dy = A.cy - B.cy;
    const double d = std::sqrt(dx * dx + dy * dy);
    const double ra = A.r, rb = B.r;
    if (d > ra + rb && rb <= theta * (d - ra) && ra <= theta * (d - rb)) {
      const double pairs = double(A.points) * double(B.points);
      Pairs& list = leaf_a && leaf_b && pairs < direct_below ? p2p : m2l;
      list.emplace_back(a, b);
      list.emplace_back(b, a);
    } else if (leaf_a && leaf_b) {
      p2p.emplace_back(a, b);
      p2p.emplace_back(b, a);
    } else if (leaf_b || (!leaf_a && ra >= rb)) {
      const int c0 = A.child_begin, c1 = A.child_begin + A.child_count;
      if (forward) {
        for (int i = c0; i < c1; ++i) more(i, b);
      } else {
        for (int i = c1 - 1; i >= c0; --i) more(i, b);
      }
    } else {
      const int c0 = B.child_begin, c1 = B.child_begin + B.child_count;
      if (forward) {
        for (int j = c0; j < c1; ++j) more(a, j);
      } else {
        for (int j = c1 - 1; j >= c0; --j) more(a, j);
      }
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
    visit(a, b, m2l, p2p, true, [&](int i, int j) { queue.emplace_back(i, j); });
  }
  const std::vector<std::pair<int, int>> tasks(queue.begin(), queue.end());
  const int task_count = int(tasks.size());
  // Each task's lists, kept between evaluations so that they grow once.
  auto& task_m2l = task_m2l_;
  auto& task_p2p = task_p2p_;
  task_m2l.resize(std::max<std::size_t>(task_m2l.size(), task_count));
  task_p2p.resize(std::max<std::size_t>(task_p2p.size(), task_count));
  for (int t = 0; t < task_count; ++t) task_m2l[t].clear(), task_p2p[t].clear();
  Kokkos::parallel_for(
      "shoal::fmm::traversal",
      Kokkos::RangePolicy<Kokkos::DefaultHostExecutionSpace, Kokkos::Schedule<Kokkos::Dynamic>>(
          0, task_count),
      [&](const int t) {
        std::vector<std::pair<int, int>> stack{tasks[t]};
        while (!stack.empty()) {
          const auto [a, b] = stack.back();
          stack.pop_back();
          // the children pushed in reverse, so that they are visited in order
          visit(a, b, task_m2l[t], task_p2p[t], false,
                [&](int i, int j) { stack.emplace_back(i, j); });
        }
      });
  Kokkos::DefaultHostExecutionSpace().fence();
  // The pairs in the order found: the breadth-first part's, then each task's (not copied into
  // one list: at 10^6 points that copy cost as much as the traversal).
  std::vector<const Pairs*> all_m2l{&m2l}, all_p2p{&p2p};
  for (int t = 0; t < task_count; ++t) {
    all_m2l.push_back(&task_m2l[t]);
    all_p2p.push_back(&task_p2p[t]);
  }

  // CSR by target, each target's sources in the order the traversal found them, written in
  // place where the execution space's memory is the host's.
  auto to_csr = [&](const std::vector<const Pairs*>& parts, View<int>& offsets,
                    View<int>& sources, const char* label) {
    std::size_t count = 0;
    for (const Pairs* part : parts) count += part->size();
    ensure(offsets, std::size_t(boxes) + 1, label);
    ensure(sources, std::max<std::size_t>(count, 1), label);
    // this evaluation's part of each View (its mirror is the View itself on the host)
    const auto off = Kokkos::subview(offsets, Kokkos::make_pair(0, boxes + 1));
    const auto src = Kokkos::subview(sources, Kokkos::make_pair(std::size_t(0), count));
    auto h_off = Kokkos::create_mirror_view(off);
    auto h_src = Kokkos::create_mirror_view(src);
    for (int i = 0; i <= boxes; ++i) h_off(i) = 0;
    for (const Pairs* part : parts) {
      for (const auto& pr : *part) ++h_off(pr.first + 1);
    }
    for (int i = 0; i < boxes; ++i) h_off(i + 1) += h_off(i);
    std::vector<int> fill(h_off.data(), h_off.data() + boxes);
    for (const Pairs* part : parts) {
      for (const auto& pr : *part) h_src(fill[pr.first]++) = pr.second;
    }
    Kokkos::deep_copy(space, off, h_off);  // nothing to copy on the host
    Kokkos::deep_copy(space, src, h_src);
    space.fence();  // the host mirrors go out of scope
    return count;
  };
  const std::size_t m2l_count = to_csr(all_m2l, m2l_offsets_, m2l_sources_, "shoal::fmm::m2l");
  to_csr(all_p2p, p2p_offsets_, p2p_sources_, "shoal::fmm::p2p");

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
  stats_.m2l = std::int64_t(m2l_count);
  for (const Pairs* part : all_p2p) {
    for (const auto& pr : *part) {
      stats_.p2p_pairs += std::int64_t(h_end(pr.first) - h_begin(pr.first)) *
                          std::int64_t(h_end(pr.second) - h_begin(pr.second));
    }
  }
}

}  // namespace shoal
