# The host side: CGAL (neighbours), HDF5 (trajectories), the simulation driver, the command line.
# Three libraries so that each part builds and tests on its own; shoal::shoal is all of them.
# shoal_analysis (the analyses of trajectories) stands on them.
add_library(shoal_neighbours delaunay.cpp)
target_link_libraries(shoal_neighbours PUBLIC Kokkos::kokkos PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)

add_library(shoal_io trajectory.cpp ordered_file_driver.cpp atomic_file.cpp output_file.cpp xdmf.cpp)
target_link_libraries(shoal_io PRIVATE HDF5::HDF5)

# The options model (options/): one description of every command's options, and the one TOML
# reader; run's options belong to the core, analyze's and the config files' to shoal_analysis.
add_library(shoal_core simulation.cpp initial_condition.cpp run.cpp version.cpp interrupt.cpp
            options/option.cpp options/toml.cpp options/run_options.cpp)
target_link_libraries(shoal_core PUBLIC shoal_neighbours shoal_io Kokkos::kokkos
                      tomlplusplus::tomlplusplus)
target_compile_definitions(shoal_core PRIVATE SHOAL_VERSION_STRING="${PROJECT_VERSION}")
add_library(shoal::shoal ALIAS shoal_core)

# The analyses of trajectories: `shoal analyze` (its pair sums are Kokkos kernels).
add_library(shoal_analysis analysis/hdbscan.cpp analysis/school_measures.cpp
            analysis/time_series.cpp analysis/correlation.cpp analysis/analysis_file.cpp
            analysis/turn.cpp analysis/analyze.cpp options/analyze_options.cpp options/config.cpp)
target_link_libraries(shoal_analysis PUBLIC shoal_core
                      PRIVATE OpenMP::OpenMP_CXX CGAL::CGAL Eigen3::Eigen HDF5::HDF5
                              PkgConfig::FFTW3 nlohmann_json::nlohmann_json Kokkos::kokkoskernels)
# The pair distances of C(r) (kernels/correlation.hpp) vectorise only where sqrt need not set
# errno, which nothing here reads; the numbers are the same.
set_source_files_properties(analysis/correlation.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# The Delaunay repair's floating-point filters assume every product rounded on its own.
set_source_files_properties(delaunay.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# nvcc's front end cannot parse toml++'s headers: the files that include them have no device
# code and no Kokkos, so nvcc_wrapper hands them to the host compiler.
if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
  set_property(SOURCE cli.cpp options/config.cpp options/toml.cpp study/study.cpp
               study/run_folder.cpp APPEND PROPERTY COMPILE_OPTIONS --host-only)
endif()

# HDBSCAN is exact on ties of distances: every distance must round alike, with no FMA contraction.
set_source_files_properties(analysis/hdbscan.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The readers that fuzz/ fuzzes carry libFuzzer's coverage counters (and nothing else does).
if(SHOAL_ENABLE_FUZZERS)
  set_property(SOURCE trajectory.cpp options/option.cpp options/toml.cpp options/config.cpp
               options/run_options.cpp options/analyze_options.cpp
               APPEND PROPERTY COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
endif()

if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper$")
  # nvcc rejects Boost.Multiprecision's constant expressions; CGAL's exact predicates use GMP.
  target_compile_definitions(shoal_neighbours PRIVATE CGAL_DO_NOT_USE_BOOST_MP)
  target_compile_definitions(shoal_analysis PRIVATE CGAL_DO_NOT_USE_BOOST_MP)
endif()

# Studies: `shoal sweep` (child processes of this shoal; Slurm job arrays; MPI where found).
add_library(shoal_study study/study.cpp study/run_folder.cpp
            study/sweep.cpp study/sweep_command.cpp study/summary.cpp study/cost.cpp study/slurm.cpp study/sweep_mpi.cpp)
target_link_libraries(shoal_study PUBLIC shoal_analysis
                      PRIVATE shoal_io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                              HDF5::HDF5 Threads::Threads)
if(MPI_CXX_FOUND)
  target_link_libraries(shoal_study PRIVATE MPI::MPI_CXX)
  target_compile_definitions(shoal_study PRIVATE SHOAL_HAVE_MPI)
endif()

foreach(lib shoal_neighbours shoal_io shoal_core shoal_analysis shoal_study)
  # The Python module (python/CMakeLists.txt) links them into a shared object.
  set_target_properties(${lib} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # Installed, shoal/ and kernels/ lie side by side under include/shoal (cmake/ShoalPackage.cmake).
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal>)
  if(SHOAL_NATIVE)
    # This build's own code and tests only: a program built against the installed package
    # chooses its own target CPU.
    target_compile_options(${lib} PUBLIC
                           $<BUILD_INTERFACE:$<$<COMPILE_LANGUAGE:CXX>:-march=native>>)
  endif()
endforeach()

# `shoal import`: tracked fish (CSV) into the trajectory layout.
add_library(shoal_import import/tracks_csv.cpp import/import.cpp import/command.cpp)
target_link_libraries(shoal_import PRIVATE shoal_core shoal_io HDF5::HDF5)
target_include_directories(shoal_import PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(shoal main.cpp cli.cpp kokkos_session.cpp plot_command.cpp)
target_link_libraries(shoal PRIVATE shoal_analysis shoal_study shoal_import HDF5::HDF5)
set_target_properties(shoal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# shoal plot and shoal movie run this python3 on build/python/shoal (python/CMakeLists.txt).
set_source_files_properties(plot_command.cpp PROPERTIES COMPILE_DEFINITIONS
                            "SHOAL_PYTHON=\"${SHOAL_PYTHON}\";SHOAL_INSTALL_PYTHONDIR=\"../lib/shoal/python\"")
add_dependencies(shoal shoal_python)
install(TARGETS shoal RUNTIME DESTINATION bin)
