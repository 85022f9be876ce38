#pragma once
/// The shape of a school in one frame (MODEL.md §4): its extent (group length L, the convex hull's
/// area, density) and its spacing (NND, VND, second-shell VND over the Voronoi neighbours).
#include <vector>

#include <Kokkos_Core.hpp>

#include "kernels/neighbour_graph.hpp"

namespace shoal::analysis {

/// \brief The convex hull of a set of points: its area and its diameter, which is the group
/// length L = max_ij |x_i - x_j| (the farthest pair are hull vertices). A hull of fewer than three
/// vertices (one or two points, or all on a line) has no area: NaN, and so has its density.
struct Hull {
  double area = 0.0;
  double diameter = 0.0;
};

/// The hull of the points `members` of (x, y), or of all points when members is empty.
Hull convex_hull(const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<int>& members = {});

/// \brief Means over the fish of distances to their Voronoi neighbours (graph: strict Voronoi
/// neighbours, DelaunayNeighbours with NeighbourEdges::voronoi):
///   nnd:         mean_i min_{j in V(i)} r_ij (the nearest neighbour is always a Voronoi one)
///   vnd:         mean_i mean_{j in V(i)} r_ij
///   second_shell mean_i mean_{k in V2(i)} r_ik, V2(i) = neighbours of neighbours, less V(i) and i
/// Fish without neighbours (N = 1) are left out; with none at all the means are NaN.
struct NeighbourDistances {
  double nnd = 0.0, vnd = 0.0, second_shell = 0.0;
};

NeighbourDistances neighbour_distances(const std::vector<double>& x, const std::vector<double>& y,
                                       const NeighbourGraph<Kokkos::HostSpace>& graph);

/// The same per fish (NaN for a fish without neighbours, or without a second shell).
struct PerFishDistances {
  std::vector<double> nnd, vnd, second_shell;
};
PerFishDistances per_fish_neighbour_distances(const std::vector<double>& x,
                                              const std::vector<double>& y,
                                              const NeighbourGraph<Kokkos::HostSpace>& graph);

}  // namespace shoal::analysis
