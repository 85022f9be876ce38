# The host side: CGAL (neighbours), HDF5 (trajectories), the simulation driver, the command line.
# Three libraries so that each part builds and tests on its own; shoal::shoal is all of them.
# shoal_analysis (the analyses of trajectories) stands apart.
add_library(shoal_neighbours delaunay.cpp)
target_link_libraries(shoal_neighbours PUBLIC Kokkos::kokkos PRIVATE CGAL::CGAL)
if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper$")
  # nvcc rejects Boost.Multiprecision's constant expressions; CGAL's exact predicates use GMP.
  target_compile_definitions(shoal_neighbours PRIVATE CGAL_DO_NOT_USE_BOOST_MP)
endif()

add_library(shoal_io trajectory.cpp ordered_file_driver.cpp)
target_link_libraries(shoal_io PRIVATE HDF5::HDF5)

add_library(shoal_core simulation.cpp initial_condition.cpp run.cpp version.cpp)
target_link_libraries(shoal_core PUBLIC shoal_neighbours shoal_io Kokkos::kokkos)
target_compile_definitions(shoal_core PRIVATE SHOAL_VERSION_STRING="${PROJECT_VERSION}")
add_library(shoal::shoal ALIAS shoal_core)

# The analyses of trajectories (host code, no Kokkos).
add_library(shoal_analysis analysis/hdbscan.cpp)
target_link_libraries(shoal_analysis PRIVATE OpenMP::OpenMP_CXX)
# HDBSCAN is exact on ties of distances: every distance must round alike, with no FMA contraction.
target_compile_options(shoal_analysis PRIVATE -ffp-contract=off)

foreach(lib shoal_neighbours shoal_io shoal_core shoal_analysis)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
  if(SHOAL_NATIVE)
    target_compile_options(${lib} PUBLIC $<$<COMPILE_LANGUAGE:CXX>:-march=native>)
  endif()
endforeach()

add_executable(shoal main.cpp cli.cpp)
target_link_libraries(shoal PRIVATE shoal_core CLI11::CLI11)
set_target_properties(shoal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
