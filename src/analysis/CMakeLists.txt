# The measures, on arrays: HDBSCAN, C(r) and xi, the time series, the turns, the school's
# measures (its pair sums are Kokkos kernels).
shoal_library(shoal_analysis hdbscan.cpp school_measures.cpp time_series.cpp correlation.cpp turn.cpp)
target_link_libraries(shoal_analysis PUBLIC shoal_core
                      PRIVATE OpenMP::OpenMP_CXX Eigen3::Eigen PkgConfig::FFTW3
                              Kokkos::kokkoskernels)
# The pair distances of C(r) (kernels/correlation.hpp) vectorise only where sqrt need not set
# errno, which nothing here reads; the numbers are the same.
set_source_files_properties(correlation.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# HDBSCAN is exact on ties of distances: every distance must round alike, with no FMA contraction.
set_source_files_properties(hdbscan.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
