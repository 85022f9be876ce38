#pragma once
#include <Kokkos_Core.hpp>

namespace shoal {

/// \brief The neighbour graph in CSR form: the neighbours of swimmer i are
/// indices(offsets(i)) ... indices(offsets(i+1) - 1), sorted ascending.
/// indices may hold more entries than offsets(N) (capacity kept between steps).
template <class MemorySpace>
struct NeighbourGraph {
  Kokkos::View<int*, MemorySpace> offsets;
  Kokkos::View<int*, MemorySpace> indices;
};

}  // namespace shoal
