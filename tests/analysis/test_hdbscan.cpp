// HDBSCAN: against a brute force written from the definitions (O(N²) core distances, Prim on the
// full mutual-reachability graph, a divisive condensed tree, excess of mass), against a port of
// the hdbscan library's pairwise condensing where no two spanning-tree weights are equal, on blobs,
// on hand-worked cases, on the edge cases, and under reordering of the input or of the threads.
// This file is built with -ffp-contract=off, as the library is, so that both round every distance
// alike.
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

namespace {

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

double distance(const Points& p, int i, int j) {
  const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  return std::sqrt(dx * dx + dy * dy);
}

std::vector<double> brute_core(const Points& p, int k) {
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
void brute_mst(const Points& p, Reference& r) {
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
void brute_clusters(const Points& p, const HdbscanOptions& o, Reference& r) {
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

Reference brute_hdbscan(const Points& p, const HdbscanOptions& o) {
  Reference r;
  const int ms = o.min_samples == 0 ? o.min_cluster_size : o.min_samples;
  r.core = brute_core(p, ms);
  brute_mst(p, r);
  brute_clusters(p, o, r);
  return r;
}

// ---- The hdbscan library's pairwise condensing (condense_tree, compute_stability, get_clusters
// with 'eom', do_labelling), meaningful where no two spanning-tree weights are equal. ----------

std::vector<int> library_labels(int n, std::vector<Reference::Edge> mst, const HdbscanOptions& o) {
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

// ---- Helpers -------------------------------------------------------------------------------

// Labels equal up to a bijection of cluster numbers.
bool same_partition(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.size() != b.size()) return false;
  std::map<int, int> ab, ba;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if ((a[i] < 0) != (b[i] < 0)) return false;
    if (a[i] < 0) continue;
    if (ab.emplace(a[i], b[i]).first->second != b[i]) return false;
    if (ba.emplace(b[i], a[i]).first->second != a[i]) return false;
  }
  return true;
}

void add_blob(Points& p, std::mt19937_64& gen, double cx, double cy, double sigma, int count) {
  std::normal_distribution<double> g(0.0, sigma);
  for (int i = 0; i < count; ++i) {
    p.x.push_back(cx + g(gen));
    p.y.push_back(cy + g(gen));
  }
}

enum class Layout { uniform, clustered, lattice, duplicates };

Points make_points(Layout layout, int n, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Points p;
  const double side = std::sqrt(static_cast<double>(n));
  switch (layout) {
    case Layout::uniform:
      for (int i = 0; i < n; ++i) {
        p.x.push_back(side * unit(gen));
        p.y.push_back(side * unit(gen));
      }
      break;
    case Layout::clustered: {  // blobs of random sizes and widths over a sparse background
      int left = n;
      while (left > n / 5) {
        const int count = std::min(left, 5 + static_cast<int>(unit(gen) * n / 4));
        add_blob(p, gen, 3 * side * unit(gen), 3 * side * unit(gen), 0.2 + unit(gen), count);
        left -= count;
      }
      for (; left > 0; --left) {
        p.x.push_back(3 * side * unit(gen));
        p.y.push_back(3 * side * unit(gen));
      }
      break;
    }
    case Layout::lattice:  // integer sites of a small grid, some taken twice: ties everywhere
      for (int i = 0; i < n; ++i) {
        p.x.push_back(std::floor(side * unit(gen)));
        p.y.push_back(std::floor(side * unit(gen)));
      }
      break;
    case Layout::duplicates:  // a clustered set, each point repeated 1 to 4 times
      for (const Points base = make_points(Layout::clustered, n / 2, seed + 1);
           p.size() < n;) {
        const int i = static_cast<int>(unit(gen) * base.size());
        for (int k = 1 + static_cast<int>(4 * unit(gen)); k > 0 && p.size() < n; --k) {
          p.x.push_back(base.x[i]);
          p.y.push_back(base.y[i]);
        }
      }
      break;
  }
  return p;
}

const char* name(Layout l) {
  switch (l) {
    case Layout::uniform: return "uniform";
    case Layout::clustered: return "clustered";
    case Layout::lattice: return "lattice";
    case Layout::duplicates: return "duplicates";
  }
  return "";
}

double total_weight(const std::vector<shoal::analysis::WeightedEdge>& mst) {
  double s = 0;
  for (const auto& e : mst) s += e.weight;
  return s;
}

// ---- Tests ---------------------------------------------------------------------------------

TEST(Hdbscan, BlobsOfDifferentSizesAndOutliers) {
  std::mt19937_64 gen(2013);
  Points p;
  const int sizes[] = {40, 80, 150};
  const double centres[][2] = {{0, 0}, {60, 0}, {20, 70}};
  for (int b = 0; b < 3; ++b) add_blob(p, gen, centres[b][0], centres[b][1], 2.0, sizes[b]);
  const double outliers[][2] = {{150, 150}, {-120, 40}, {60, -140}, {-90, -90}, {200, 0}};
  for (const auto& o : outliers) {
    p.x.push_back(o[0]);
    p.y.push_back(o[1]);
  }
  HdbscanOptions options;
  options.min_cluster_size = 15;
  const Clustering c = shoal::analysis::hdbscan(p.x, p.y, options);
  ASSERT_EQ(c.count, 3);
  int first = 0;
  for (int b = 0; b < 3; ++b) {  // numbered by smallest index: blob b is cluster b
    for (int i = first; i < first + sizes[b]; ++i) ASSERT_EQ(c.labels[i], b) << "point " << i;
    first += sizes[b];
  }
  for (int i = first; i < p.size(); ++i) EXPECT_EQ(c.labels[i], -1) << "outlier " << i;
}

TEST(Hdbscan, HandWorkedLine) {
  // min_samples = 1: plain single linkage. The tree: 6 leaves at 1/18; {0,1,2} and {3,4,5} are
  // born at 1/8 and end at lambda 1 (two equal edges each, removed at once), stability 2.625
  // each, more than the root's 1/18 + 6/8.
  const Points p{{0, 1, 2, 10, 11, 12, 30}, {0, 0, 0, 0, 0, 0, 0}};
  for (bool single : {false, true}) {
    const Clustering c = shoal::analysis::hdbscan(p.x, p.y, {2, 1, single});
    EXPECT_EQ(c.count, 2);
    EXPECT_EQ(c.labels, (std::vector<int>{0, 0, 0, 1, 1, 1, -1}));
  }
}

TEST(Hdbscan, EqualStabilityKeepsTheParent) {
  // The root (stability 4 x 1/2) against {0, 1} and {3, 4} (2 x (1 - 1/2) each): equal, and the
  // libraries' strict comparison keeps the root when it may be chosen.
  const Points p{{0, 1, 3, 4}, {0, 0, 0, 0}};
  EXPECT_EQ(shoal::analysis::hdbscan(p.x, p.y, {2, 1, true}).labels, std::vector<int>(4, 0));
  EXPECT_EQ(shoal::analysis::hdbscan(p.x, p.y, {2, 1, false}).labels,
            (std::vector<int>{0, 0, 1, 1}));
}

TEST(Hdbscan, SingleClusterOnlyWhenAllowed) {
  // Equal gaps: the root falls apart into single points at one level and has no child cluster.
  const Points p{{0, 1, 2, 3, 4}, {0, 0, 0, 0, 0}};
  const Clustering none = shoal::analysis::hdbscan(p.x, p.y, {2, 1, false});
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.labels, std::vector<int>(5, -1));
  const Clustering one = shoal::analysis::hdbscan(p.x, p.y, {2, 1, true});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.labels, std::vector<int>(5, 0));
  // One Gaussian blob with a far outlier: the root is the cluster, the outlier is noise.
  std::mt19937_64 gen(7);
  Points blob;
  add_blob(blob, gen, 0, 0, 1.0, 100);
  blob.x.push_back(50);
  blob.y.push_back(50);
  const Clustering b = shoal::analysis::hdbscan(blob.x, blob.y, {10, 0, true});
  const Reference r = brute_hdbscan(blob, {10, 0, true});
  EXPECT_EQ(b.labels, r.labels);
  EXPECT_EQ(b.count, 1);
  EXPECT_EQ(b.labels.back(), -1);
}

TEST(Hdbscan, CoreDistancesCountThePointItself) {
  const std::vector<double> x{0, 1, 3}, y{0, 0, 0};
  EXPECT_EQ(shoal::analysis::core_distances(x, y, 1), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(shoal::analysis::core_distances(x, y, 2), (std::vector<double>{1, 1, 2}));
  EXPECT_EQ(shoal::analysis::core_distances(x, y, 3), (std::vector<double>{3, 2, 3}));
  EXPECT_EQ(shoal::analysis::core_distances(x, y, 9), (std::vector<double>{3, 2, 3}));  // clamped
}

TEST(Hdbscan, CoincidentPoints) {
  // Two stacks of 10 copies: core distance 0, lambda = inf inside, two clusters.
  Points p;
  for (int i = 0; i < 10; ++i) {
    p.x.insert(p.x.end(), {0.0, 10.0});
    p.y.insert(p.y.end(), {0.0, 0.0});
  }
  p.x.push_back(40);
  p.y.push_back(0);
  const Clustering c = shoal::analysis::hdbscan(p.x, p.y, {5, 0, false});
  EXPECT_EQ(c.count, 2);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(c.labels[i], i % 2);
  EXPECT_EQ(c.labels[20], -1);
  // All points at one place: no child cluster; with allow_single_cluster, one cluster.
  const std::vector<double> same(12, 3.5);
  EXPECT_EQ(shoal::analysis::hdbscan(same, same, {5, 0, false}).count, 0);
  const Clustering one = shoal::analysis::hdbscan(same, same, {5, 0, true});
  EXPECT_EQ(one.count, 1);
  EXPECT_EQ(one.labels, std::vector<int>(12, 0));
}

TEST(Hdbscan, EdgeCasesAndErrors) {
  using shoal::analysis::hdbscan;
  const Clustering empty = hdbscan({}, {}, {});
  EXPECT_TRUE(empty.labels.empty());
  EXPECT_EQ(empty.count, 0);
  const Clustering few = hdbscan({0, 1, 2, 3}, {0, 0, 0, 0}, {5, 1, true});
  EXPECT_EQ(few.labels, std::vector<int>(4, -1));
  EXPECT_EQ(few.count, 0);

  const Points p = make_points(Layout::clustered, 60, 3);
  EXPECT_EQ(hdbscan(p.x, p.y, {5, 500, false}).labels, hdbscan(p.x, p.y, {5, 60, false}).labels);
  EXPECT_EQ(hdbscan(p.x, p.y, {5, 0, false}).labels, hdbscan(p.x, p.y, {5, 5, false}).labels);

  auto message = [&](std::vector<double> x, std::vector<double> y, HdbscanOptions o) {
    try {
      hdbscan(x, y, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message({0, 1, 2, nan}, {0, 0, 0, 0}, {}).find("point 3 has a non-finite"),
            std::string::npos);
  EXPECT_NE(message({0, 1}, {0, -kInf}, {}).find("point 1 has a non-finite"), std::string::npos);
  EXPECT_NE(message({0, 1}, {0}, {}).find("differ in length"), std::string::npos);
  for (int bad : {1, 0, -3})
    EXPECT_NE(message({0, 1}, {0, 1}, {bad, 0, false}).find("min_cluster_size"), std::string::npos);
  EXPECT_NE(message({0, 1}, {0, 1}, {5, -1, false}).find("min_samples"), std::string::npos);
  EXPECT_THROW(shoal::analysis::core_distances({0}, {0}, 0), std::invalid_argument);
  EXPECT_THROW(shoal::analysis::mutual_reachability_mst({0}, {kInf}, 1), std::invalid_argument);
}

TEST(Hdbscan, MatchesBruteForce) {
  const std::pair<int, int> params[] = {{5, 0}, {2, 1}, {5, 1}, {3, 7}, {10, 5}, {15, 15}, {4, 2}};
  int cases = 0, clusters = 0, noise_cases = 0;
  for (Layout layout : {Layout::uniform, Layout::clustered, Layout::lattice, Layout::duplicates})
    for (int n : {50, 137, 300, 500})
      for (unsigned seed = 1; seed <= (n > 300 ? 3u : 6u); ++seed) {
        const Points p = make_points(layout, n, 100 * seed + n);
        for (auto [mcs, ms] : params)
          for (int mode = 0; mode < 3; ++mode) {  // no single cluster; the libraries' rule; shoal's
            const bool single = mode > 0;
            const HdbscanOptions o{mcs, ms, single, mode == 1 ? 1.0 : 2.0};
            const Reference r = brute_hdbscan(p, o);
            const int k = ms == 0 ? mcs : ms;
            const std::string where = std::string(name(layout)) + " n=" + std::to_string(n) +
                                      " seed=" + std::to_string(seed) + " mcs=" +
                                      std::to_string(mcs) + " ms=" + std::to_string(ms) +
                                      (single ? " single margin " + std::to_string(o.single_cluster_margin) : "");
            ASSERT_EQ(shoal::analysis::core_distances(p.x, p.y, k), r.core) << where;
            const auto mst = shoal::analysis::mutual_reachability_mst(p.x, p.y, k);
            ASSERT_EQ(mst.size(), static_cast<std::size_t>(n - 1)) << where;
            ASSERT_LE(std::abs(total_weight(mst) - r.mst_weight), 1e-12 * r.mst_weight) << where;
            const Clustering c = shoal::analysis::hdbscan(p.x, p.y, o);
            ASSERT_EQ(c.labels, r.labels) << where;
            ASSERT_EQ(c.count, r.count) << where;
            ++cases;
            clusters += c.count;
            noise_cases += std::count(c.labels.begin(), c.labels.end(), -1) > 0;
          }
      }
  // The cases are not trivial: clusters and noise both occur.
  EXPECT_GT(clusters, 2 * cases);
  EXPECT_GT(noise_cases, cases / 2);
}

TEST(Hdbscan, MatchesTheLibraryWithoutTies) {
  int compared = 0;
  for (Layout layout : {Layout::uniform, Layout::clustered})
    for (int n : {80, 250})
      for (unsigned seed = 1; seed <= 8; ++seed) {
        const Points p = make_points(layout, n, 7 * seed + n);
        for (auto [mcs, ms] : {std::pair{5, 1}, {3, 1}, {10, 1}, {5, 0}, {8, 3}})
          for (int mode = 0; mode < 3; ++mode) {  // no single cluster; the libraries' rule; shoal's
            const bool single = mode > 0;
            const HdbscanOptions o{mcs, ms, single, mode == 1 ? 1.0 : 2.0};
            const Reference r = brute_hdbscan(p, o);
            std::vector<double> w;
            for (const auto& e : r.mst) w.push_back(e.w);
            std::sort(w.begin(), w.end());
            if (std::adjacent_find(w.begin(), w.end()) != w.end()) continue;  // ties
            const Clustering c = shoal::analysis::hdbscan(p.x, p.y, o);
            EXPECT_TRUE(same_partition(c.labels, library_labels(n, r.mst, o)))
                << name(layout) << " n=" << n << " seed=" << seed << " mcs=" << mcs
                << " ms=" << ms << (single ? " single margin " + std::to_string(o.single_cluster_margin) : "");
            ++compared;
          }
      }
  EXPECT_GT(compared, 100);
}

/// Two uniform discs of 500 points, radius 5 (neighbour spacing about 0.4), a gap apart.
Points two_discs(double gap, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points p;
  for (int d = 0; d < 2; ++d)
    for (int i = 0; i < 500; ++i) {
      const double r = 5.0 * std::sqrt(u(g)), a = 2.0 * M_PI * u(g);
      p.x.push_back(r * std::cos(a) + (d == 1 ? 10.0 + gap : 0.0));
      p.y.push_back(r * std::sin(a));
    }
  return p;
}

TEST(Hdbscan, OneSchoolNearTheBoundaryStaysOneCluster) {
  // Two discs 0.8 apart, two neighbour spacings, touch as one school: the whole set's stability
  // and its children's sum tie (ratios 0.6-1.2 over the seeds), so the libraries' rule split some
  // copies and not others, as it made a run's counts go 1, 44, 1, 10. With the margin every copy
  // is one cluster; parts 3.0 apart (seven spacings, ratios 3-4.7) are still two.
  std::set<int> libraries;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const Points p = two_discs(0.8, seed);
    libraries.insert(shoal::analysis::hdbscan(p.x, p.y, {5, 0, true, 1.0}).count);
    EXPECT_EQ(shoal::analysis::hdbscan(p.x, p.y, {5, 0, true}).count, 1) << "seed " << seed;
    const Points apart = two_discs(3.0, seed);
    EXPECT_EQ(shoal::analysis::hdbscan(apart.x, apart.y, {5, 0, true}).count, 2) << "seed " << seed;
  }
  EXPECT_GT(libraries.size(), 1u) << "the construction no longer sits at the libraries' boundary";
}

TEST(Hdbscan, IndependentOfInputOrder) {
  // Ties (a lattice with repeated sites) must not make the result depend on the points' order.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Points p = make_points(Layout::lattice, 400, seed);
    std::vector<int> perm(p.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937_64(seed));
    Points q;
    for (int i : perm) {
      q.x.push_back(p.x[i]);
      q.y.push_back(p.y[i]);
    }
    for (auto [mcs, ms] : {std::pair{5, 0}, {4, 2}, {8, 3}}) {
      const Clustering a = shoal::analysis::hdbscan(p.x, p.y, {mcs, ms, false});
      const Clustering b = shoal::analysis::hdbscan(q.x, q.y, {mcs, ms, false});
      std::vector<int> a_permuted;
      for (int i : perm) a_permuted.push_back(a.labels[i]);
      EXPECT_TRUE(same_partition(a_permuted, b.labels)) << "seed " << seed;
      EXPECT_EQ(a.count, b.count);
    }
  }
}

TEST(Hdbscan, IndependentOfTheThreadCount) {
  // Large enough for the parallel searches, with ties (points repeated 1 to 4 times).
  const Points p = make_points(Layout::duplicates, 20000, 11);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const Clustering one = shoal::analysis::hdbscan(p.x, p.y, {});
  const auto mst_one = shoal::analysis::mutual_reachability_mst(p.x, p.y, 5);
  omp_set_num_threads(2);
  const Clustering two = shoal::analysis::hdbscan(p.x, p.y, {});
  const auto mst_two = shoal::analysis::mutual_reachability_mst(p.x, p.y, 5);
  omp_set_num_threads(threads);
  EXPECT_EQ(one.labels, two.labels);
  EXPECT_GT(one.count, 10);
  ASSERT_EQ(mst_one.size(), mst_two.size());
  for (std::size_t i = 0; i < mst_one.size(); ++i) {
    EXPECT_EQ(mst_one[i].a, mst_two[i].a);
    EXPECT_EQ(mst_one[i].b, mst_two[i].b);
    EXPECT_EQ(mst_one[i].weight, mst_two[i].weight);
  }
}

}  // namespace
