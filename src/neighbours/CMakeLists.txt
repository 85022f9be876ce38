# The Voronoi neighbours of every step: CGAL's Delaunay on the host, and its repair.
shoal_library(shoal_neighbours delaunay.cpp)
target_link_libraries(shoal_neighbours PUBLIC Kokkos::kokkos PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
# The Delaunay repair's floating-point filters assume every product rounded on its own.
set_source_files_properties(delaunay.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
