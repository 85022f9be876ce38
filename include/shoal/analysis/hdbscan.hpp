#pragma once
#include <vector>

namespace shoal::analysis {

struct HdbscanOptions {
  int min_cluster_size = 5;  // scikit-learn's and the hdbscan library's default; at least 2
  int min_samples = 0;       // 0 means "= min_cluster_size"; counts the point itself
  bool allow_single_cluster = false;  // scikit-learn's default
  /// With allow_single_cluster, the whole set is one cluster unless the clusters below it hold
  /// more than this many times its stability (1: the libraries' rule, the root loses to any
  /// larger sum). A cohesive school sits near a tie of the two: the run from shoal's initial
  /// disc (N = 1000) has ratios 0.91, 1.01, 0.98, 1.01 at t = 3-6, so the libraries' rule gave
  /// 1, 44, 1, 10 clusters, the density's noise deciding. Two discs of 500 fish (neighbour
  /// spacing about 0.4) a gap apart reach a ratio of 1 at a gap of 0.8, 2 at 1.5-2.0 and 3-4.7
  /// at 3.0: with 2 a school is split where its parts are some five spacings apart, and its
  /// noise no longer does it.
  double single_cluster_margin = 2.0;
};

struct Clustering {
  std::vector<int> labels;  // per point: 0..count-1, or -1 for noise
  int count = 0;
};

/// \brief HDBSCAN* (Campello, Moulavi & Sander 2013) of 2D points, Euclidean, with flat clusters
/// by excess of mass: scikit-learn's HDBSCAN and the hdbscan library with
/// `cluster_selection_method='eom'` and `cluster_selection_epsilon=0`.
///
/// - Core distance: the distance to the min_samples-th nearest point counting the point itself
///   (scikit-learn's convention, so min_samples = 1 gives 0; recent versions of the hdbscan library
///   do not count the point, so their min_samples = m is ours m + 1). A min_samples above N is
///   clamped to N. Mutual reachability: max(core_a, core_b, |a - b|); lambda = 1 / distance.
/// - The hierarchy is that of the minimum spanning tree of the mutual-reachability graph, with
///   edges of equal weight removed simultaneously, as Campello et al. define it: a cluster that
///   falls apart at one level into several pieces gives new clusters if two or more pieces have at
///   least min_cluster_size points, keeps its identity in the one such piece otherwise, and the
///   points of the smaller pieces fall out of it at that level. So the result does not depend on
///   the order of equal weights (the libraries merge ties pairwise in their sort order, and then a
///   small piece that separates at the same level as two large ones joins one of them; here it
///   falls out of their parent). Without ties the two definitions agree.
/// - Stability of a cluster: the sum over its points of (lambda at which the point leaves it -
///   lambda at its birth), the root born at 0, summed level by level in increasing lambda; the sum
///   of the children's stabilities is taken in increasing order, so that equal inputs give equal
///   sums. Selection bottom-up, the children winning only if their sum is strictly larger; the
///   root is a candidate only with allow_single_cluster, where its children must beat
///   single_cluster_margin times its stability (1 for the libraries' rule), and if selected it
///   labels only the points that leave it at its last level or later (the libraries' rule).
/// - Coincident points: with at least min_samples copies their core distance is 0, they join at
///   lambda = +inf and a cluster holding them has infinite stability, as in the libraries.
/// - Clusters are numbered in the order of their smallest point index. Fewer than
///   min_cluster_size points (N = 0 included) are all noise.
///
/// O(N log N): core distances from a kd-tree, the spanning tree by Borůvka over the same kd-tree
/// pruned in the mutual-reachability metric, exact (ties broken by index); O(N) memory. OpenMP
/// threads; the result does not depend on their number.
/// Throws std::invalid_argument if x and y differ in length, a coordinate is not finite,
/// min_cluster_size < 2 or min_samples < 0.
Clustering hdbscan(const std::vector<double>& x, const std::vector<double>& y,
                   const HdbscanOptions& options);

/// The core distances hdbscan uses: per point, the distance to its min_samples-th nearest point,
/// itself included (min_samples >= 1, clamped to N).
std::vector<double> core_distances(const std::vector<double>& x, const std::vector<double>& y,
                                   int min_samples);

struct WeightedEdge {
  int a, b;  // point indices
  double weight;
};

/// A minimum spanning tree of the mutual-reachability graph with that min_samples: N - 1 edges
/// (none for N < 2), in the order Borůvka adds them.
std::vector<WeightedEdge> mutual_reachability_mst(const std::vector<double>& x,
                                                  const std::vector<double>& y, int min_samples);

}  // namespace shoal::analysis
