#pragma once
#include <memory>
#include <stdexcept>
#include <string>

#include <Kokkos_Core.hpp>

#include "kernels/neighbour_graph.hpp"

namespace shoal {

/// Thrown when two swimmers sit at exactly the same position (the flow is singular there).
struct CoincidentSwimmers : std::runtime_error {
  CoincidentSwimmers(int first, int second);
  int first, second;
};

/// Which edges of the triangulation make the neighbour graph. Where four or more swimmers lie on
/// one circle (a lattice) the Delaunay triangulation picks some diagonals arbitrarily; their
/// Voronoi cells touch in a single point. `delaunay` keeps every edge (the simulation: such ties
/// have probability zero there), `voronoi` keeps only pairs whose cells share an edge of positive
/// length (the analyses' VND, exact on lattices).
enum class NeighbourEdges { delaunay, voronoi };

/// \brief The Voronoi neighbours of a school: CGAL's 2D Delaunay triangulation of all positions
/// (exact predicates, range insertion with the swimmer index as vertex info), turned into CSR.
/// Fewer than three swimmers or a collinear school give the chain of sorted points.
/// The triangulation and buffers are kept between calls so that a step allocates nothing.
class DelaunayNeighbours {
 public:
  DelaunayNeighbours();
  ~DelaunayNeighbours();
  DelaunayNeighbours(DelaunayNeighbours&&) noexcept;
  DelaunayNeighbours& operator=(DelaunayNeighbours&&) noexcept;

  /// Fills graph (resized as needed; rows sorted ascending, symmetric) from x, y.
  /// Throws CoincidentSwimmers if two positions are equal, std::domain_error if one is NaN or
  /// infinite (CGAL's predicates are undefined there).
  void build(Kokkos::View<const double*, Kokkos::HostSpace> x,
             Kokkos::View<const double*, Kokkos::HostSpace> y,
             NeighbourGraph<Kokkos::HostSpace>& graph,
             NeighbourEdges edges = NeighbourEdges::delaunay);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal
