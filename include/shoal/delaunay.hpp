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
             NeighbourGraph<Kokkos::HostSpace>& graph);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal
