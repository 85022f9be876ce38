// HDBSCAN: against a brute force written from the definitions (O(N²) core distances, Prim on the
// full mutual-reachability graph, a divisive condensed tree, excess of mass), against a port of
// the hdbscan library's pairwise condensing where no two spanning-tree weights are equal, on blobs,
// on hand-worked cases, on the edge cases, and under reordering of the input or of the threads.
// This file is built with -ffp-contract=off, as the library is, so that both round every distance
// alike.
#include "hdbscan_reference.hpp"

namespace {

using namespace shoal::hdbscan_test;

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
