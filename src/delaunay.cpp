#include "shoal/delaunay.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

namespace shoal {

CoincidentSwimmers::CoincidentSwimmers(int first_, int second_)
    : std::runtime_error("swimmers " + std::to_string(first_) + " and " + std::to_string(second_) +
                         " are at the same position"),
      first(first_),
      second(second_) {}

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase>;
using Triangulation = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using Point = Kernel::Point_2;

// Rows hold about six entries: insertion sort beats std::sort there.
void sort_row(int* begin, int* end) {
  for (int* i = begin + 1; i < end; ++i) {
    const int v = *i;
    int* j = i;
    for (; j > begin && *(j - 1) > v; --j) *j = *(j - 1);
    *j = v;
  }
}

}  // namespace

struct DelaunayNeighbours::Impl {
  Triangulation dt;
  // Kept between calls; clear() keeps their capacity.
  std::vector<std::pair<Point, int>> pairs;
  std::vector<std::pair<int, int>> edges;  // swimmer indices of each finite edge
  std::vector<int> cursor;                 // per swimmer: next free slot of its row
  std::vector<char> has_vertex;

  // Called when CGAL merged equal points: names one merged swimmer and the one it sits on.
  [[noreturn]] void throw_coincident(int n) {
    has_vertex.assign(n, 0);
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v)
      has_vertex[v->info()] = 1;
    for (int i = 0; i < n; ++i) {
      if (has_vertex[i]) continue;
      // A linear scan (error path only) rather than locate(), which has no face in dimension 0.
      for (int j = 0; j < n; ++j)
        if (j != i && pairs[j].first == pairs[i].first)
          throw CoincidentSwimmers(std::min(i, j), std::max(i, j));
    }
    throw CoincidentSwimmers(-1, -1);  // unreachable: fewer vertices means a swimmer is missing
  }
};

DelaunayNeighbours::DelaunayNeighbours() : impl_(std::make_unique<Impl>()) {}
DelaunayNeighbours::~DelaunayNeighbours() = default;
DelaunayNeighbours::DelaunayNeighbours(DelaunayNeighbours&&) noexcept = default;
DelaunayNeighbours& DelaunayNeighbours::operator=(DelaunayNeighbours&&) noexcept = default;

void DelaunayNeighbours::build(Kokkos::View<const double*, Kokkos::HostSpace> x,
                               Kokkos::View<const double*, Kokkos::HostSpace> y,
                               NeighbourGraph<Kokkos::HostSpace>& graph, NeighbourEdges edges) {
  if (x.extent(0) != y.extent(0))
    throw std::invalid_argument("DelaunayNeighbours::build: x and y differ in length");
  const int n = static_cast<int>(x.extent(0));
  Impl& m = *impl_;

  m.pairs.clear();
  for (int i = 0; i < n; ++i) {
    // CGAL's predicates are undefined on NaN or infinity (it may loop or crash): refuse them here.
    if (!std::isfinite(x(i)) || !std::isfinite(y(i)))
      throw std::domain_error("DelaunayNeighbours::build: swimmer " + std::to_string(i) +
                              " has a non-finite position");
    m.pairs.emplace_back(Point(x(i), y(i)), i);
  }
  m.dt.clear();
  m.dt.insert(m.pairs.begin(), m.pairs.end());  // spatially sorted range insertion
  if (static_cast<int>(m.dt.number_of_vertices()) < n) m.throw_coincident(n);

  // Finite edges in dimension 1 are the segments of the sorted chain, in dimension 2 the
  // triangle sides; an edge (f, k) joins the two vertices of f other than vertex k.
  m.edges.clear();
  for (auto e = m.dt.finite_edges_begin(); e != m.dt.finite_edges_end(); ++e) {
    const auto face = e->first;
    const int k = e->second;
    if (edges == NeighbourEdges::voronoi && m.dt.dimension() == 2) {
      // The dual Voronoi edge has zero length when the vertex across the edge lies on this
      // face's circumcircle (exact predicate). Hull edges have an infinite dual: always kept.
      const auto across = face->neighbor(k);
      if (!m.dt.is_infinite(face) && !m.dt.is_infinite(across) &&
          m.dt.side_of_oriented_circle(face, across->vertex(across->index(face))->point()) ==
              CGAL::ON_ORIENTED_BOUNDARY)
        continue;
    }
    m.edges.emplace_back(face->vertex(Triangulation::cw(k))->info(),
                         face->vertex(Triangulation::ccw(k))->info());
  }

  if (static_cast<int>(graph.offsets.extent(0)) != n + 1) {
    if (graph.offsets.data() == nullptr)
      graph.offsets = Kokkos::View<int*, Kokkos::HostSpace>("shoal::neighbours::offsets", n + 1);
    else
      Kokkos::realloc(graph.offsets, n + 1);  // every entry is rewritten below
  }
  const std::size_t entries = 2 * m.edges.size();
  if (graph.indices.extent(0) < entries) {
    // Headroom so that a school whose edge count wobbles does not reallocate every step.
    const std::size_t capacity = entries + entries / 4 + 16;
    if (graph.indices.data() == nullptr)
      graph.indices = Kokkos::View<int*, Kokkos::HostSpace>("shoal::neighbours::indices", capacity);
    else
      Kokkos::realloc(graph.indices, capacity);  // old contents are not needed
  }
  int* offsets = graph.offsets.data();
  int* indices = graph.indices.data();

  // Degrees, then their prefix sum, then the rows filled through a cursor per swimmer.
  std::fill(offsets, offsets + n + 1, 0);
  for (const auto& [a, b] : m.edges) {
    ++offsets[a + 1];
    ++offsets[b + 1];
  }
  for (int i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
  m.cursor.assign(offsets, offsets + n);
  for (const auto& [a, b] : m.edges) {
    indices[m.cursor[a]++] = b;
    indices[m.cursor[b]++] = a;
  }
  for (int i = 0; i < n; ++i) sort_row(indices + offsets[i], indices + offsets[i + 1]);
}

}  // namespace shoal
