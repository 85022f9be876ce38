#include "shoal/analysis/hdbscan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace shoal::analysis {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kLeafSize = 16;
constexpr int kMaxDepth = 128;  // median splits: the depth is about log2(N / kLeafSize)
// Below this many points a thread team costs more than it saves.
constexpr int kParallelPoints = 4096;

void check_input(const char* where, const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size())
    throw std::invalid_argument(std::string(where) + ": x and y differ in length");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument(std::string(where) + ": point " + std::to_string(i) +
                                  " has a non-finite coordinate");
}

// The one squared distance; the library is built with -ffp-contract=off so that every call
// rounds alike and equal distances stay equal (ties decide the hierarchy).
inline double dist2(double ax, double ay, double bx, double by) {
  const double dx = ax - bx, dy = ay - by;
  return dx * dx + dy * dy;
}

// A kd-tree with the points stored in tree order; a child's node index is larger than its
// parent's, so a reverse sweep is bottom-up. A node's box is the tight box of its points.
struct KdTree {
  struct Node {
    double xmin, xmax, ymin, ymax;
    int begin, end;
    int left = -1, right = -1;  // -1: a leaf
  };
  std::vector<double> x, y;
  std::vector<int> index;  // tree position -> input index
  std::vector<Node> nodes;

  KdTree(const std::vector<double>& px, const std::vector<double>& py) {
    const int n = static_cast<int>(px.size());
    index.resize(n);
    std::iota(index.begin(), index.end(), 0);
    if (n == 0) return;
    nodes.reserve(2 * (n / kLeafSize + 1));
    std::vector<int> stack{make_node(px, py, 0, n)};
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      const Node nd = nodes[id];
      if (nd.end - nd.begin <= kLeafSize) continue;
      const bool split_x = nd.xmax - nd.xmin >= nd.ymax - nd.ymin;
      const int mid = nd.begin + (nd.end - nd.begin) / 2;
      std::nth_element(index.begin() + nd.begin, index.begin() + mid, index.begin() + nd.end,
                       [&](int a, int b) { return split_x ? px[a] < px[b] : py[a] < py[b]; });
      const int left = make_node(px, py, nd.begin, mid);
      const int right = make_node(px, py, mid, nd.end);
      nodes[id].left = left;
      nodes[id].right = right;
      stack.push_back(left);
      stack.push_back(right);
    }
    x.resize(n);
    y.resize(n);
    for (int i = 0; i < n; ++i) {
      x[i] = px[index[i]];
      y[i] = py[index[i]];
    }
  }

  int make_node(const std::vector<double>& px, const std::vector<double>& py, int begin, int end) {
    Node nd{kInf, -kInf, kInf, -kInf, begin, end};
    for (int i = begin; i < end; ++i) {
      nd.xmin = std::min(nd.xmin, px[index[i]]);
      nd.xmax = std::max(nd.xmax, px[index[i]]);
      nd.ymin = std::min(nd.ymin, py[index[i]]);
      nd.ymax = std::max(nd.ymax, py[index[i]]);
    }
    nodes.push_back(nd);
    return static_cast<int>(nodes.size()) - 1;
  }

  // A lower bound of dist2 to any point in the box: rounding is monotone, so it never exceeds it.
  double box_dist2(const Node& nd, double px, double py) const {
    const double dx = std::max({0.0, nd.xmin - px, px - nd.xmax});
    const double dy = std::max({0.0, nd.ymin - py, py - nd.ymax});
    return dx * dx + dy * dy;
  }
};


// Squared core distances in tree order: the k-th smallest dist2 from each point, itself included.
std::vector<double> core_dist2(const KdTree& tree, int k) {
  const int n = static_cast<int>(tree.x.size());
  std::vector<double> core2(n, 0.0);
  if (k <= 1) return core2;
#pragma omp parallel if (n >= kParallelPoints)
  {
    std::vector<double> heap;  // max-heap of the k smallest so far
    heap.reserve(k);
    int stack[kMaxDepth];
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      const double px = tree.x[i], py = tree.y[i];
      heap.clear();
      int top = 0;
      stack[top++] = 0;
      while (top > 0) {
        const KdTree::Node& nd = tree.nodes[stack[--top]];
        const bool full = static_cast<int>(heap.size()) == k;
        // A box no nearer than the k-th cannot change the k-th value.
        if (full && tree.box_dist2(nd, px, py) >= heap.front()) continue;
        if (nd.left < 0) {
          for (int j = nd.begin; j < nd.end; ++j) {
            const double d2 = dist2(px, py, tree.x[j], tree.y[j]);
            if (static_cast<int>(heap.size()) < k) {
              heap.push_back(d2);
              std::push_heap(heap.begin(), heap.end());
            } else if (d2 < heap.front()) {
              std::pop_heap(heap.begin(), heap.end());
              heap.back() = d2;
              std::push_heap(heap.begin(), heap.end());
            }
          }
          continue;
        }
        const double dl = tree.box_dist2(tree.nodes[nd.left], px, py);
        const double dr = tree.box_dist2(tree.nodes[nd.right], px, py);
        stack[top++] = dl <= dr ? nd.right : nd.left;  // the nearer child is popped first
        stack[top++] = dl <= dr ? nd.left : nd.right;
      }
      core2[i] = heap.front();
    }
  }
  return core2;
}

// An edge in tree positions, ordered by (squared weight, smaller end, larger end): a strict total
// order, so Borůvka's picks all belong to one spanning tree even among equal weights.
struct Edge {
  double w2 = kInf;
  int lo = -1, hi = -1;
};

inline bool edge_less(double w2, int a, int b, const Edge& e) {
  const int lo = std::min(a, b), hi = std::max(a, b);
  if (w2 != e.w2) return w2 < e.w2;
  return lo != e.lo ? lo < e.lo : hi < e.hi;
}

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

// Borůvka: each round, every component finds its lightest outgoing edge in the
// mutual-reachability metric by kd-tree searches from its points, pruning boxes whose lower bound
// max(core_p, least core in the box, box distance) exceeds the best edge so far, and boxes that
// hold only the component's own points.
std::vector<Edge> boruvka_mst(const KdTree& tree, const std::vector<double>& core2) {
  const int n = static_cast<int>(tree.x.size());
  const int num_nodes = static_cast<int>(tree.nodes.size());
  std::vector<Edge> mst;
  if (n < 2) return mst;
  mst.reserve(n - 1);

  std::vector<double> node_core2(num_nodes);
  for (int id = num_nodes - 1; id >= 0; --id) {
    const KdTree::Node& nd = tree.nodes[id];
    if (nd.left < 0)
      node_core2[id] = *std::min_element(core2.begin() + nd.begin, core2.begin() + nd.end);
    else
      node_core2[id] = std::min(node_core2[nd.left], node_core2[nd.right]);
  }

  std::vector<int> parent(n), comp(n), node_comp(num_nodes);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> members(n), start(n + 1), roots;
  std::vector<Edge> best;
  int components = n;
  while (components > 1) {
    for (int i = 0; i < n; ++i) comp[i] = find_root(parent, i);
    // node_comp: the one component of a node's points, or -1 if they are in several.
    for (int id = num_nodes - 1; id >= 0; --id) {
      const KdTree::Node& nd = tree.nodes[id];
      if (nd.left < 0) {
        int c = comp[nd.begin];
        for (int j = nd.begin + 1; j < nd.end && c >= 0; ++j)
          if (comp[j] != c) c = -1;
        node_comp[id] = c;
      } else {
        const int l = node_comp[nd.left];
        node_comp[id] = l == node_comp[nd.right] ? l : -1;
      }
    }
    // The points of each component, contiguous and in tree order (a counting sort).
    std::fill(start.begin(), start.end(), 0);
    for (int i = 0; i < n; ++i) ++start[comp[i] + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    {
      std::vector<int> cursor(start.begin(), start.end() - 1);
      for (int i = 0; i < n; ++i) members[cursor[comp[i]]++] = i;
    }
    roots.clear();
    for (int i = 0; i < n; ++i)
      if (comp[i] == i) roots.push_back(i);
    best.assign(roots.size(), Edge{});

#pragma omp parallel for schedule(dynamic, 16) if (n >= kParallelPoints)
    for (int r = 0; r < static_cast<int>(roots.size()); ++r) {
      const int c = roots[r];
      Edge e;
      int stack[kMaxDepth];
      for (int m = start[c]; m < start[c + 1]; ++m) {
        const int p = members[m];
        const double cp = core2[p];
        if (cp > e.w2) continue;  // every edge of p weighs at least its core distance
        const double px = tree.x[p], py = tree.y[p];
        int top = 0;
        stack[top++] = 0;
        while (top > 0) {
          const int id = stack[--top];
          if (node_comp[id] == c) continue;
          const KdTree::Node& nd = tree.nodes[id];
          // At an equal bound an edge may still come first in the order; among a node's points
          // the first candidate is at its first position (the order grows with q for fixed p).
          const double bound = std::max({cp, node_core2[id], tree.box_dist2(nd, px, py)});
          if (bound > e.w2 || (bound == e.w2 && !edge_less(bound, p, nd.begin, e))) continue;
          if (nd.left < 0) {
            for (int q = nd.begin; q < nd.end; ++q) {
              if (comp[q] == c) continue;
              const double w2 =
                  std::max({cp, core2[q], dist2(px, py, tree.x[q], tree.y[q])});
              if (edge_less(w2, p, q, e)) e = Edge{w2, std::min(p, q), std::max(p, q)};
            }
            continue;
          }
          const double dl = tree.box_dist2(tree.nodes[nd.left], px, py);
          const double dr = tree.box_dist2(tree.nodes[nd.right], px, py);
          stack[top++] = dl <= dr ? nd.right : nd.left;
          stack[top++] = dl <= dr ? nd.left : nd.right;
        }
      }
      best[r] = e;
    }

    for (const Edge& e : best) {
      const int a = find_root(parent, e.lo), b = find_root(parent, e.hi);
      if (a == b) continue;  // both components picked the same edge
      parent[std::max(a, b)] = std::min(a, b);
      mst.push_back(e);
      --components;
    }
  }
  return mst;
}

// The single-linkage hierarchy with equal weights merged at once: leaves 0..n-1 are the points,
// then one node per component formed at each level, children before parents; the root is last.
struct Hierarchy {
  std::vector<double> level;   // per node: the distance at which it forms (leaves: 0)
  std::vector<int> size;       // per node: its number of points
  std::vector<int> child_begin, children;  // CSR over nodes
};

Hierarchy build_hierarchy(int n, std::vector<std::pair<double, std::pair<int, int>>> edges) {
  Hierarchy h;
  h.level.assign(n, 0.0);
  h.size.assign(n, 1);
  h.child_begin.assign(n + 1, 0);
  std::sort(edges.begin(), edges.end());
  std::vector<int> parent(n), node_of(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::iota(node_of.begin(), node_of.end(), 0);
  std::vector<int> old_roots;
  std::vector<std::pair<int, int>> grouped;  // (new root, old root)
  for (std::size_t g = 0; g < edges.size();) {
    std::size_t g_end = g;
    while (g_end < edges.size() && edges[g_end].first == edges[g].first) ++g_end;
    // Find every end's component before any union of this level, then unite.
    old_roots.clear();
    for (std::size_t e = g; e < g_end; ++e) {
      old_roots.push_back(find_root(parent, edges[e].second.first));
      old_roots.push_back(find_root(parent, edges[e].second.second));
    }
    for (std::size_t e = 0; e < old_roots.size(); e += 2) {
      const int a = find_root(parent, old_roots[e]), b = find_root(parent, old_roots[e + 1]);
      parent[std::max(a, b)] = std::min(a, b);
    }
    grouped.clear();
    for (const int r : old_roots) grouped.emplace_back(find_root(parent, r), r);
    std::sort(grouped.begin(), grouped.end());
    grouped.erase(std::unique(grouped.begin(), grouped.end()), grouped.end());
    for (std::size_t i = 0; i < grouped.size();) {
      const int root = grouped[i].first;
      const int node = static_cast<int>(h.level.size());
      int size = 0;
      for (; i < grouped.size() && grouped[i].first == root; ++i) {
        h.children.push_back(node_of[grouped[i].second]);
        size += h.size[node_of[grouped[i].second]];
      }
      h.level.push_back(edges[g].first);
      h.size.push_back(size);
      h.child_begin.push_back(static_cast<int>(h.children.size()));
      node_of[root] = node;
    }
    g = g_end;
  }
  return h;
}

// Condensed tree and excess-of-mass selection; labels per hierarchy leaf.
std::vector<int> select_clusters(const Hierarchy& h, int n, const HdbscanOptions& options) {
  const int mcs = options.min_cluster_size;
  std::vector<int> cluster_parent{-1};
  std::vector<double> birth{0.0}, stability{0.0}, last_lambda{0.0};
  std::vector<int> exit_cluster(n);
  std::vector<double> exit_lambda(n);

  std::vector<int> subtree;
  auto fall_out = [&](int node, int cluster, double lambda) {
    subtree.assign(1, node);
    while (!subtree.empty()) {
      const int v = subtree.back();
      subtree.pop_back();
      if (v < n) {
        exit_cluster[v] = cluster;
        exit_lambda[v] = lambda;
      } else {
        for (int k = h.child_begin[v]; k < h.child_begin[v + 1]; ++k)
          subtree.push_back(h.children[k]);
      }
    }
  };

  const int root = static_cast<int>(h.level.size()) - 1;
  std::vector<std::pair<int, int>> work{{root, 0}};  // (hierarchy node, its cluster)
  std::vector<int> big;
  while (!work.empty()) {
    const auto [node, c] = work.back();
    work.pop_back();
    const double w = h.level[node];
    const double lambda = w > 0 ? 1.0 / w : kInf;
    big.clear();
    int small_points = 0;
    for (int k = h.child_begin[node]; k < h.child_begin[node + 1]; ++k) {
      const int child = h.children[k];
      if (h.size[child] >= mcs)
        big.push_back(child);
      else
        small_points += h.size[child];
    }
    for (int k = h.child_begin[node]; k < h.child_begin[node + 1]; ++k)
      if (h.size[h.children[k]] < mcs) fall_out(h.children[k], c, lambda);
    if (big.size() == 1) {  // the cluster goes on in its one large piece, shrunk
      stability[c] += (lambda - birth[c]) * small_points;
      last_lambda[c] = lambda;
      work.emplace_back(big[0], c);
      continue;
    }
    // A split (or the cluster's end): all its points leave it here.
    stability[c] += (lambda - birth[c]) * h.size[node];
    last_lambda[c] = lambda;
    for (const int child : big) {
      cluster_parent.push_back(c);
      birth.push_back(lambda);
      stability.push_back(0.0);
      last_lambda.push_back(lambda);
      work.emplace_back(child, static_cast<int>(birth.size()) - 1);
    }
  }

  // Excess of mass, bottom-up (a cluster's index is larger than its parent's).
  const int num_clusters = static_cast<int>(birth.size());
  std::vector<std::vector<double>> child_stability(num_clusters);
  std::vector<char> chose_self(num_clusters, 0);
  for (int c = num_clusters - 1; c >= 0; --c) {
    std::vector<double>& kids = child_stability[c];
    std::sort(kids.begin(), kids.end());
    const double below = std::accumulate(kids.begin(), kids.end(), 0.0);
    const bool candidate = c > 0 || options.allow_single_cluster;
    // The root (the whole school) needs a margin: see HdbscanOptions::single_cluster_margin.
    const double margin = c == 0 ? options.single_cluster_margin : 1.0;
    if (candidate && !(below > margin * stability[c])) {
      chose_self[c] = 1;
    } else {
      stability[c] = below;
    }
    if (c > 0) child_stability[cluster_parent[c]].push_back(stability[c]);
  }
  // A cluster is selected if it chose itself and no ancestor did; label_of: the selected
  // cluster at or above each cluster, or -1.
  std::vector<int> label_of(num_clusters, -1);
  for (int c = 0; c < num_clusters; ++c) {
    const int above = c > 0 ? label_of[cluster_parent[c]] : -1;
    label_of[c] = above >= 0 ? above : (chose_self[c] ? c : -1);
  }
  std::vector<int> labels(n);
  for (int p = 0; p < n; ++p) {
    int l = label_of[exit_cluster[p]];
    if (l == 0 && exit_lambda[p] < last_lambda[0]) l = -1;  // the selected root's rule
    labels[p] = l;
  }
  return labels;
}

}  // namespace

std::vector<double> core_distances(const std::vector<double>& x, const std::vector<double>& y,
                                   int min_samples) {
  check_input("core_distances", x, y);
  if (min_samples < 1) throw std::invalid_argument("core_distances: min_samples must be >= 1");
  const int n = static_cast<int>(x.size());
  const KdTree tree(x, y);
  const std::vector<double> core2 = core_dist2(tree, std::min(min_samples, n));
  std::vector<double> core(n);
  for (int i = 0; i < n; ++i) core[tree.index[i]] = std::sqrt(core2[i]);
  return core;
}

std::vector<WeightedEdge> mutual_reachability_mst(const std::vector<double>& x,
                                                  const std::vector<double>& y, int min_samples) {
  check_input("mutual_reachability_mst", x, y);
  if (min_samples < 1)
    throw std::invalid_argument("mutual_reachability_mst: min_samples must be >= 1");
  const int n = static_cast<int>(x.size());
  const KdTree tree(x, y);
  const std::vector<Edge> mst = boruvka_mst(tree, core_dist2(tree, std::min(min_samples, n)));
  std::vector<WeightedEdge> out;
  out.reserve(mst.size());
  for (const Edge& e : mst) out.push_back({tree.index[e.lo], tree.index[e.hi], std::sqrt(e.w2)});
  return out;
}

Clustering hdbscan(const std::vector<double>& x, const std::vector<double>& y,
                   const HdbscanOptions& options) {
  check_input("hdbscan", x, y);
  if (options.min_cluster_size < 2)
    throw std::invalid_argument("hdbscan: min_cluster_size must be >= 2");
  if (options.min_samples < 0) throw std::invalid_argument("hdbscan: min_samples must be >= 0");
  const int n = static_cast<int>(x.size());
  Clustering result;
  result.labels.assign(n, -1);
  if (n < options.min_cluster_size) return result;

  const int min_samples = options.min_samples == 0 ? options.min_cluster_size : options.min_samples;
  const KdTree tree(x, y);
  const std::vector<Edge> mst = boruvka_mst(tree, core_dist2(tree, std::min(min_samples, n)));
  // Levels are distances, not their squares: two squares may round to one distance.
  std::vector<std::pair<double, std::pair<int, int>>> edges;
  edges.reserve(mst.size());
  for (const Edge& e : mst) edges.push_back({std::sqrt(e.w2), {e.lo, e.hi}});
  const std::vector<int> labels = select_clusters(build_hierarchy(n, std::move(edges)), n, options);

  // Renumber by smallest input index.
  std::vector<int> by_input(n);
  for (int i = 0; i < n; ++i) by_input[tree.index[i]] = labels[i];
  std::vector<int> number(n + 1, -1);  // clusters are fewer than points
  for (int i = 0; i < n; ++i) {
    const int l = by_input[i];
    if (l < 0) continue;
    if (number[l] < 0) number[l] = result.count++;
    result.labels[i] = number[l];
  }
  return result;
}

}  // namespace shoal::analysis
