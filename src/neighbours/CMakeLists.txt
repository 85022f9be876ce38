# The Voronoi neighbours of every step: CGAL's Delaunay on the host, and its repair. One job a file:
# delaunay.cpp the calls, repair.cpp the repair's search and flips, rows.cpp the graph's rows; the
# private headers hold the shared state (delaunay_impl.hpp), the exact predicates' filters and the
# threads' shares.
shoal_library(shoal_neighbours delaunay.cpp repair.cpp rows.cpp)
target_link_libraries(shoal_neighbours PUBLIC Kokkos::kokkos PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
# The repair's floating-point filters (exact_predicates.hpp) assume every product rounded on its
# own: every file of the library, so that whichever includes the filters is built so.
target_compile_options(shoal_neighbours PRIVATE -ffp-contract=off)
