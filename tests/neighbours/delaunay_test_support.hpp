#pragma once
// What the Delaunay's tests share: host views and rows, the rows' well-formedness, and exact
// integer points with a brute-force triangulation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <omp.h>

#include "shoal/neighbours/delaunay.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"
#include "test_helpers.hpp"

namespace shoal::delaunay_test {


using HostView = Kokkos::View<double*, Kokkos::HostSpace>;
using Graph = shoal::NeighbourGraph<Kokkos::HostSpace>;
using Rows = std::vector<std::vector<int>>;

inline HostView to_view(const std::vector<double>& v, const std::string& label) {
  HostView out(label, v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out(i) = v[i];
  return out;
}

inline Rows build_rows(shoal::DelaunayNeighbours& dn, const std::vector<double>& x,
                const std::vector<double>& y, Graph& graph) {
  dn.build(to_view(x, "x"), to_view(y, "y"), graph);
  const int n = static_cast<int>(x.size());
  EXPECT_EQ(graph.offsets.extent(0), static_cast<std::size_t>(n + 1));
  EXPECT_EQ(graph.offsets(0), 0);
  EXPECT_LE(static_cast<std::size_t>(graph.offsets(n)), graph.indices.extent(0));
  Rows rows(n);
  for (int i = 0; i < n; ++i)
    for (int k = graph.offsets(i); k < graph.offsets(i + 1); ++k) rows[i].push_back(graph.indices(k));
  return rows;
}

inline Rows build_rows(const std::vector<double>& x, const std::vector<double>& y) {
  shoal::DelaunayNeighbours dn;
  Graph graph;
  return build_rows(dn, x, y, graph);
}

// Sorted, no self-neighbour, no repeats, j in row i <=> i in row j.
inline void expect_well_formed(const Rows& rows) {
  const int n = static_cast<int>(rows.size());
  std::set<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(std::is_sorted(rows[i].begin(), rows[i].end())) << "row " << i;
    EXPECT_EQ(std::adjacent_find(rows[i].begin(), rows[i].end()), rows[i].end()) << "row " << i;
    for (int j : rows[i]) {
      ASSERT_GE(j, 0);
      ASSERT_LT(j, n);
      EXPECT_NE(j, i) << "self-neighbour";
      edges.emplace(i, j);
    }
  }
  for (const auto& [i, j] : edges) EXPECT_TRUE(edges.count({j, i})) << i << " -> " << j << " only";
}

// Points on the grid k / 2^20, k < 2^20, all distinct: the coordinates are exact doubles, and the
// brute force below decides every predicate exactly on the integers k.
struct GridPoints {
  std::vector<std::int64_t> kx, ky;
  std::vector<double> x, y;
};

inline GridPoints random_grid_points(int n, unsigned seed) {
  constexpr std::int64_t side = 1 << 20;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::int64_t> coord(0, side - 1);
  std::set<std::pair<std::int64_t, std::int64_t>> used;
  GridPoints p;
  while (static_cast<int>(p.kx.size()) < n) {
    const std::int64_t a = coord(rng), b = coord(rng);
    if (!used.emplace(a, b).second) continue;
    p.kx.push_back(a);
    p.ky.push_back(b);
    p.x.push_back(static_cast<double>(a) / side);
    p.y.push_back(static_cast<double>(b) / side);
  }
  return p;
}

using Int = __int128;

inline Int orient(const GridPoints& p, int a, int b, int c) {
  const Int bx = p.kx[b] - p.kx[a], by = p.ky[b] - p.ky[a];
  const Int cx = p.kx[c] - p.kx[a], cy = p.ky[c] - p.ky[a];
  return bx * cy - by * cx;
}

// > 0 iff d is strictly inside the circle through a, b, c (counter-clockwise). Differences are
// below 2^21, so every product stays below 2^87: exact in 128 bits.
inline Int incircle(const GridPoints& p, int a, int b, int c, int d) {
  const Int ax = p.kx[a] - p.kx[d], ay = p.ky[a] - p.ky[d];
  const Int bx = p.kx[b] - p.kx[d], by = p.ky[b] - p.ky[d];
  const Int cx = p.kx[c] - p.kx[d], cy = p.ky[c] - p.ky[d];
  const Int a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  return a2 * (bx * cy - by * cx) - b2 * (ax * cy - ay * cx) + c2 * (ax * by - ay * bx);
}

// The Delaunay triangles by definition (no point strictly inside the circumcircle), their edges
// as rows. Fails the test if four points are cocircular (the triangulation would not be unique).
inline Rows brute_force_rows(const GridPoints& p, int* triangles) {
  const int n = static_cast<int>(p.kx.size());
  std::vector<std::set<int>> adj(n);
  *triangles = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        const Int o = orient(p, i, j, k);
        if (o == 0) continue;
        const int b = o > 0 ? j : k, c = o > 0 ? k : j;
        bool empty = true;
        for (int l = 0; l < n && empty; ++l) {
          if (l == i || l == j || l == k) continue;
          const Int s = incircle(p, i, b, c, l);
          EXPECT_NE(s, 0) << "cocircular points: choose another seed";
          empty = s < 0;
        }
        if (!empty) continue;
        ++*triangles;
        for (auto [u, v] : {std::pair{i, j}, std::pair{j, k}, std::pair{i, k}}) {
          adj[u].insert(v);
          adj[v].insert(u);
        }
      }
  Rows rows(n);
  for (int i = 0; i < n; ++i) rows[i].assign(adj[i].begin(), adj[i].end());
  return rows;
}

// Number of convex-hull vertices (strictly convex corners), by brute force.
inline int hull_vertices(const GridPoints& p) {
  const int n = static_cast<int>(p.kx.size());
  int h = 0;
  for (int i = 0; i < n; ++i) {
    // i is a corner iff some line through i has every other point strictly on one side:
    // i.e. it is the endpoint of a hull edge (i, j) with all others strictly left of it.
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      bool edge = true;
      for (int l = 0; l < n && edge; ++l)
        if (l != i && l != j) edge = orient(p, i, j, l) > 0;
      if (edge) {
        ++h;
        break;
      }
    }
  }
  return h;
}


}  // namespace shoal::delaunay_test
