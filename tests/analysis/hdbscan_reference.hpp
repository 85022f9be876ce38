#pragma once
// The references HDBSCAN is tested against (tests/analysis/test_hdbscan.cpp, built with
// -ffp-contract=off so that both round every distance alike): a brute force written from the
// definitions (O(N²) core distances, Prim on the full mutual-reachability graph, a divisive
// condensed tree, excess of mass), and a port of the hdbscan library's pairwise condensing.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

#include "shoal/analysis/hdbscan.hpp"

namespace shoal::hdbscan_test {

using shoal::analysis::Clustering;
using shoal::analysis::HdbscanOptions;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Points {
  std::vector<double> x, y;
  int size() const { return static_cast<int>(x.size()); }
};

// ---- The brute force, from the definitions --------------------------------------------------

struct Reference {
  std::vector<double> core;
  struct Edge {
    int a, b;
    double w;
  };
  std::vector<Edge> mst;
  double mst_weight = 0;
  std::vector<int> labels;
  int count = 0;
};

inline double distance(const Points& p, int i, int j) {
  const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  return std::sqrt(dx * dx + dy * dy);
}

inline std::vector<double> brute_core(const Points& p, int k) {
  const int n = p.size();
  std::vector<double> core(n), d(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) d[j] = distance(p, i, j);
    std::sort(d.begin(), d.end());
    core[i] = d[std::min(k, n) - 1];  // d[0] is the point itself
  }
  return core;
}

// Prim on the complete mutual-reachability graph.
inline void brute_mst(const Points& p, Reference& r) {
  const int n = p.size();
  auto mr = [&](int i, int j) { return std::max({r.core[i], r.core[j], distance(p, i, j)}); };
  std::vector<char> in(n, 0);
  std::vector<double> key(n, kInf);
  std::vector<int> from(n, -1);
  if (n == 0) return;
  key[0] = 0;
  for (int step = 0; step < n; ++step) {
    int u = -1;
    for (int j = 0; j < n; ++j)
      if (!in[j] && (u < 0 || key[j] < key[u])) u = j;
    in[u] = 1;
    if (from[u] >= 0) {
      r.mst.push_back({from[u], u, key[u]});
      r.mst_weight += key[u];
    }
    for (int j = 0; j < n; ++j)
      if (!in[j] && mr(u, j) < key[j]) {
        key[j] = mr(u, j);
        from[j] = u;
      }
  }
}

// Top down, as Campello et al. describe it: in a cluster's point set S, remove every spanning-tree
// edge of the largest weight w at once; the connected pieces with at least min_cluster_size points
// are new clusters if there are two or more, the cluster itself if one; the other points leave.
inline void brute_clusters(const Points& p, const HdbscanOptions& o, Reference& r) {
  const int n = p.size(), mcs = o.min_cluster_size;
  r.labels.assign(n, -1);
  if (n < mcs) return;
  struct Cluster {
    int parent;
    double birth, stability = 0, last_lambda = 0;
    std::vector<int> children;
  };
  std::vector<Cluster> clusters{{-1, 0.0, 0, 0, {}}};
  std::vector<int> exit_cluster(n);
  std::vector<double> exit_lambda(n);
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  for (const auto& e : r.mst) {
    adj[e.a].push_back({e.b, e.w});
    adj[e.b].push_back({e.a, e.w});
  }
  std::vector<std::pair<std::vector<int>, int>> todo;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  todo.push_back({all, 0});
  std::vector<int> in_set(n, 0), piece_of(n, -1);
  int stamp = 0;
  while (!todo.empty()) {
    auto [set, c] = todo.back();
    todo.pop_back();
    while (true) {
      ++stamp;
      for (int i : set) in_set[i] = stamp;
      double w = -1;
      for (const auto& e : r.mst)
        if (in_set[e.a] == stamp && in_set[e.b] == stamp) w = std::max(w, e.w);
      const double lambda = w > 0 ? 1 / w : kInf;
      std::vector<std::vector<int>> pieces;
      for (int i : set) piece_of[i] = -1;
      for (int s : set) {
        if (piece_of[s] >= 0) continue;
        pieces.emplace_back();
        std::vector<int> queue{s};
        piece_of[s] = static_cast<int>(pieces.size()) - 1;
        while (!queue.empty()) {
          const int u = queue.back();
          queue.pop_back();
          pieces.back().push_back(u);
          for (auto [v, wv] : adj[u])
            if (in_set[v] == stamp && wv < w && piece_of[v] < 0) {
              piece_of[v] = piece_of[s];
              queue.push_back(v);
            }
        }
      }
      std::vector<std::vector<int>> big;
      int small = 0;
      for (auto& piece : pieces) {
        if (static_cast<int>(piece.size()) >= mcs) {
          big.push_back(piece);
          continue;
        }
        small += static_cast<int>(piece.size());
        for (int i : piece) {
          exit_cluster[i] = c;
          exit_lambda[i] = lambda;
        }
      }
      clusters[c].last_lambda = lambda;
      if (big.size() == 1) {
        clusters[c].stability += (lambda - clusters[c].birth) * small;
        set = big[0];
        continue;
      }
      clusters[c].stability += (lambda - clusters[c].birth) * static_cast<double>(set.size());
      for (auto& piece : big) {
        clusters.push_back({c, lambda, 0, 0, {}});
        clusters[c].children.push_back(static_cast<int>(clusters.size()) - 1);
        todo.push_back({piece, static_cast<int>(clusters.size()) - 1});
      }
      break;
    }
  }
  // Excess of mass: a cluster keeps itself unless its children's best sum is strictly larger.
  std::vector<char> chose(clusters.size(), 0);
  auto eom = [&](auto&& self, int c) -> double {
    std::vector<double> kids;
    for (int k : clusters[c].children) kids.push_back(self(self, k));
    std::sort(kids.begin(), kids.end());
    double sum = 0;
    for (double s : kids) sum += s;
    const double margin = c == 0 ? o.single_cluster_margin : 1.0;
    if ((c != 0 || o.allow_single_cluster) && !(sum > margin * clusters[c].stability)) {
      chose[c] = 1;
      return clusters[c].stability;
    }
    return sum;
  };
  eom(eom, 0);
  // A point belongs to the highest chosen cluster on its way up.
  std::vector<int> raw(n, -1);
  for (int i = 0; i < n; ++i) {
    for (int c = exit_cluster[i]; c >= 0; c = clusters[c].parent)
      if (chose[c]) raw[i] = c;
    if (raw[i] == 0 && exit_lambda[i] < clusters[0].last_lambda) raw[i] = -1;
  }
  std::map<int, int> number;
  for (int i = 0; i < n; ++i) {
    if (raw[i] < 0) continue;
    auto it = number.emplace(raw[i], static_cast<int>(number.size())).first;
    r.labels[i] = it->second;
  }
  r.count = static_cast<int>(number.size());
}

inline Reference brute_hdbscan(const Points& p, const HdbscanOptions& o) {
  Reference r;
  const int ms = o.min_samples == 0 ? o.min_cluster_size : o.min_samples;
  r.core = brute_core(p, ms);
  brute_mst(p, r);
  brute_clusters(p, o, r);
  return r;
}

// ---- The hdbscan library's pairwise condensing (condense_tree, compute_stability, get_clusters
// with 'eom', do_labelling), meaningful where no two spanning-tree weights are equal. ----------

inline std::vector<int> library_labels(int n, std::vector<Reference::Edge> mst, const HdbscanOptions& o) {
  const int mcs = o.min_cluster_size;
  std::sort(mst.begin(), mst.end(),
            [](const Reference::Edge& a, const Reference::Edge& b) { return a.w < b.w; });
  // Single linkage: row i merges left and right into node n + i at distance w.
  struct Row {
    int left, right;
    double w;
    int size;
  };
  std::vector<Row> rows;
  std::vector<int> uf(2 * n), size(2 * n, 1);
  std::iota(uf.begin(), uf.end(), 0);
  auto find = [&](int i) {
    while (uf[i] != i) i = uf[i];
    return i;
  };
  for (const auto& e : mst) {
    const int a = find(e.a), b = find(e.b), node = n + static_cast<int>(rows.size());
    rows.push_back({a, b, e.w, size[a] + size[b]});
    uf[a] = uf[b] = node;
    size[node] = size[a] + size[b];
  }
  auto count = [&](int v) { return v < n ? 1 : rows[v - n].size; };
  auto leaves = [&](int v, std::vector<int>& out) {
    std::vector<int> stack{v};
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      if (u < n) {
        out.push_back(u);
      } else {
        stack.push_back(rows[u - n].left);
        stack.push_back(rows[u - n].right);
      }
    }
  };
  // Condensed rows (parent cluster, child cluster or point, lambda, child size).
  struct Cond {
    int parent, child;
    double lambda;
    int size;
  };
  std::vector<Cond> tree;
  const int root = 2 * n - 2;
  std::vector<int> relabel(2 * n, -1);
  relabel[root] = n;
  int next = n + 1;
  std::vector<int> queue{root};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int node = queue[q];
    if (node < n) continue;
    const Row& row = rows[node - n];
    const double lambda = row.w > 0 ? 1 / row.w : kInf;
    const int l = row.left, r = row.right, lc = count(l), rc = count(r);
    auto drop = [&](int side) {
      std::vector<int> pts;
      leaves(side, pts);
      for (int pt : pts) tree.push_back({relabel[node], pt, lambda, 1});
    };
    if (lc >= mcs && rc >= mcs) {
      relabel[l] = next++;
      tree.push_back({relabel[node], relabel[l], lambda, lc});
      relabel[r] = next++;
      tree.push_back({relabel[node], relabel[r], lambda, rc});
      queue.push_back(l);
      queue.push_back(r);
    } else if (lc < mcs && rc < mcs) {
      drop(l);
      drop(r);
    } else if (lc < mcs) {
      relabel[r] = relabel[node];
      drop(l);
      queue.push_back(r);
    } else {
      relabel[l] = relabel[node];
      drop(r);
      queue.push_back(l);
    }
  }
  const int num_clusters = next - n;
  std::vector<double> birth(num_clusters, 0), stability(num_clusters, 0);
  for (const Cond& c : tree)
    if (c.size > 1) birth[c.child - n] = c.lambda;
  for (const Cond& c : tree) stability[c.parent - n] += (c.lambda - birth[c.parent - n]) * c.size;
  std::vector<char> is_cluster(num_clusters, 1);
  is_cluster[0] = o.allow_single_cluster;
  std::vector<std::vector<int>> kids(num_clusters);
  for (const Cond& c : tree)
    if (c.size > 1) kids[c.parent - n].push_back(c.child - n);
  for (int c = num_clusters - 1; c >= (o.allow_single_cluster ? 0 : 1); --c) {
    double sub = 0;
    for (int k : kids[c]) sub += stability[k];
    if (sub > (c == 0 ? o.single_cluster_margin : 1.0) * stability[c]) {
      is_cluster[c] = 0;
      stability[c] = sub;
    } else {
      std::vector<int> stack(kids[c]);
      while (!stack.empty()) {
        const int k = stack.back();
        stack.pop_back();
        is_cluster[k] = 0;
        stack.insert(stack.end(), kids[k].begin(), kids[k].end());
      }
    }
  }
  std::vector<int> parent_of(num_clusters, -1), point_parent(n);
  std::vector<double> point_lambda(n);
  double root_max = 0;
  for (const Cond& c : tree) {
    if (c.size > 1)
      parent_of[c.child - n] = c.parent - n;
    else {
      point_parent[c.child] = c.parent - n;
      point_lambda[c.child] = c.lambda;
    }
    if (c.parent == n) root_max = std::max(root_max, c.lambda);
  }
  std::vector<int> labels(n, -1);
  for (int i = 0; i < n; ++i) {
    int c = point_parent[i];
    while (c > 0 && !is_cluster[c]) c = parent_of[c];
    if (c > 0 || (c == 0 && is_cluster[0] && point_lambda[i] >= root_max)) labels[i] = c;
  }
  return labels;
}

}  // namespace shoal::hdbscan_test
