find_package(GTest REQUIRED)
find_package(nlohmann_json REQUIRED CONFIG)

# The folders mirror src/ (and kernels/); support/ holds what the tests share: the gtest main,
# the helpers, the backends' fixtures, the command-line fixture.
# Kernel tests are written once against SHOAL_TEST_SPACE and compiled once per enabled backend
# (one generated translation unit per topic and backend). Host-only tests are compiled once.
set(shoal_backend_topics kernels/flow kernels/flow_switch kernels/fmm kernels/vision kernels/update
    kernels/observables core/simulation core/reference kernels/correlation kernels/turn)
set(shoal_host_topics neighbours/delaunay neighbours/delaunay_repair io/trajectory io/checkpoints
    io/trajectory_reader io/trajectory_kill kernels/random analysis/hdbscan analysis/analysis
    options/options import/import import/trackers io/atomic_file core/text)

set(shoal_backends)
kokkos_check(DEVICES Serial RETURN_VALUE has_serial)
kokkos_check(DEVICES OpenMP RETURN_VALUE has_openmp)
kokkos_check(DEVICES Cuda RETURN_VALUE has_cuda)
if(has_serial)
  list(APPEND shoal_backends Serial)
endif()
if(has_openmp)
  list(APPEND shoal_backends OpenMP)
endif()
if(has_cuda)
  list(APPEND shoal_backends Cuda)
endif()

# The Delaunay's private headers, tested on their own.
list(APPEND shoal_host_topics neighbours/exact_predicates neighbours/thread_shares)

# Host code (CGAL, HDF5, the generator): one binary.
set(host_sources support/main.cpp support/helpers.cpp)
foreach(topic IN LISTS shoal_host_topics)
  get_filename_component(folder ${topic} DIRECTORY)
  get_filename_component(name ${topic} NAME)
  list(APPEND host_sources ${folder}/test_${name}.cpp)
endforeach()
add_executable(shoal_host_tests ${host_sources})
target_link_libraries(shoal_host_tests PRIVATE shoal::shoal
                      HDF5::HDF5 GTest::gtest nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# nvcc cannot parse toml++'s headers; the options' tests have no device code (src/CMakeLists.txt).
shoal_host_only(options/test_options.cpp)
# The brute-force HDBSCAN must round every distance as the library does (no FMA contraction).
set_source_files_properties(analysis/test_hdbscan.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The Delaunay's private headers (src/neighbours/*.hpp) are found through src/; its filters'
# error bounds assume no FMA contraction, as the library is built.
target_include_directories(shoal_host_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
set_source_files_properties(neighbours/test_exact_predicates.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# Kernels and the simulation: one binary, each topic compiled once per backend.
set(kernel_sources support/main.cpp support/helpers.cpp)
foreach(backend IN LISTS shoal_backends)
  foreach(topic IN LISTS shoal_backend_topics)
    get_filename_component(folder ${topic} DIRECTORY)
    get_filename_component(name ${topic} NAME)
    set(generated ${CMAKE_CURRENT_BINARY_DIR}/generated/test_${name}_${backend}.cpp)
    file(WRITE ${generated}.in
      "#define SHOAL_TEST_SPACE Kokkos::${backend}\n"
      "#define SHOAL_TEST_SUITE ${backend}\n"
      "#include \"${folder}/test_${name}.hpp\"\n")  # found through tests/ on the include path
    configure_file(${generated}.in ${generated} COPYONLY)
    list(APPEND kernel_sources ${generated})
  endforeach()
endforeach()
add_executable(shoal_kernel_tests ${kernel_sources})
target_link_libraries(shoal_kernel_tests PRIVATE shoal::shoal GTest::gtest
                      nlohmann_json::nlohmann_json)

foreach(t shoal_host_tests shoal_kernel_tests)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/support)
endforeach()
# The build's absolute paths go into two small files only, so that ccache shares every other
# object between clones of the project.
set_source_files_properties(support/helpers.cpp PROPERTIES
  COMPILE_DEFINITIONS SHOAL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

add_test(NAME host COMMAND shoal_host_tests)
set_tests_properties(host PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS unit)
# The whole suite at one and at two OpenMP threads; the long physics runs on their own label.
foreach(threads 1 2)
  add_test(NAME kernels.threads${threads}
           COMMAND shoal_kernel_tests --gtest_filter=-*Physics*)
  set_tests_properties(kernels.threads${threads} PROPERTIES
    ENVIRONMENT "OMP_NUM_THREADS=${threads};OMP_PROC_BIND=false" LABELS unit)
endforeach()
add_test(NAME physics COMMAND shoal_kernel_tests --gtest_filter=*Physics*)
set_tests_properties(physics PROPERTIES
  ENVIRONMENT "OMP_NUM_THREADS=2;OMP_PROC_BIND=false" LABELS physics TIMEOUT 1800)

# The executable end to end (needs h5diff from hdf5-tools).
add_executable(shoal_cli_tests cli/test_cli.cpp cli/test_cli_restart.cpp cli/test_cli_input.cpp
                               cli/test_cli_memory.cpp support/cli_executable.cpp)
target_link_libraries(shoal_cli_tests PRIVATE shoal_io shoal_run HDF5::HDF5 GTest::gtest_main)
set_source_files_properties(support/cli_executable.cpp PROPERTIES
  COMPILE_DEFINITIONS "SHOAL_EXECUTABLE=\"$<TARGET_FILE:shoal>\";SHOAL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
add_dependencies(shoal_cli_tests shoal)
add_executable(shoal_cli_analyze_tests cli/test_cli_analyze.cpp cli/test_cli_analyze_outputs.cpp
                                       cli/test_cli_import.cpp
                                       support/helpers.cpp support/cli_executable.cpp)
target_link_libraries(shoal_cli_analyze_tests PRIVATE shoal_io HDF5::HDF5 GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_include_directories(shoal_cli_analyze_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_include_directories(shoal_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_cli_analyze_tests shoal)
# cli.threads: the runs that start the overlap's std::thread or compare thread counts, on their
# own for the tsan preset (CMakePresets.json); cli: the rest.
set(shoal_cli_threads "Cli.overlap_of_the_delaunay_and_the_flow_gives_the_same_run:Cli.same_seed_is_bit_identical_across_threads_and_backends:Cli.restart_equals_a_run_never_interrupted")
add_test(NAME cli COMMAND shoal_cli_tests --gtest_filter=-${shoal_cli_threads})
add_test(NAME cli.threads COMMAND shoal_cli_tests --gtest_filter=${shoal_cli_threads})
add_test(NAME cli.analyze COMMAND shoal_cli_analyze_tests)
set_tests_properties(cli.analyze PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS cli TIMEOUT 900)
set_tests_properties(cli cli.threads PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS cli TIMEOUT 900)

# `shoal export` end to end and the GSD file layer; the exports read back by gsd, MDAnalysis and
# ASE (Debian's python3-gsd, python3-mdanalysis, python3-ase).
add_executable(shoal_export_tests export/test_export.cpp support/cli_executable.cpp)
target_link_libraries(shoal_export_tests PRIVATE shoal_export shoal_io HDF5::HDF5 GTest::gtest_main)
target_include_directories(shoal_export_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_export_tests shoal)
add_test(NAME cli.export COMMAND shoal_export_tests)
add_test(NAME python.export COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
         ${CMAKE_CURRENT_SOURCE_DIR}/export/test_export_readback.py)
set_tests_properties(cli.export PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS cli TIMEOUT 300)
set_tests_properties(python.export PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SHOAL_EXECUTABLE=$<TARGET_FILE:shoal>;PYTHONDONTWRITEBYTECODE=1;OMP_PROC_BIND=false"
  LABELS python TIMEOUT 300)
# Faults (label faults): every writer on a full disk, on a tmpfs each test mounts (root or
# CAP_SYS_ADMIN, as CI runs; each test skips, saying why, where it cannot mount).
add_executable(shoal_fault_tests cli/test_cli_disk_full.cpp support/cli_executable.cpp)
target_link_libraries(shoal_fault_tests PRIVATE shoal_io HDF5::HDF5 GTest::gtest_main)
target_include_directories(shoal_fault_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_fault_tests shoal)
add_test(NAME faults.disk COMMAND shoal_fault_tests)
set_tests_properties(faults.disk PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=2"
                     LABELS faults TIMEOUT 600)

# Studies: the study file and its expansion (test_study.cpp); `shoal sweep` end to end, killed and
# resumed, with a failing run, under MPI (test_study_cli.cpp); against a real Slurm
# (test_study_slurm.cpp, label slurm).
add_executable(shoal_study_tests study/test_study.cpp support/cli_executable.cpp)
target_link_libraries(shoal_study_tests PRIVATE shoal_study GTest::gtest_main)
target_include_directories(shoal_study_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_test(NAME study COMMAND shoal_study_tests)
set_tests_properties(study PROPERTIES LABELS unit)

add_executable(shoal_study_cli_tests study/test_study_cli.cpp support/cli_executable.cpp)
target_link_libraries(shoal_study_cli_tests PRIVATE shoal_run GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_include_directories(shoal_study_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_study_cli_tests shoal)
add_test(NAME study.cli COMMAND shoal_study_cli_tests)
set_tests_properties(study.cli PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS cli TIMEOUT 300)
add_executable(shoal_study_slurm_tests study/test_study_slurm.cpp support/cli_executable.cpp)
target_link_libraries(shoal_study_slurm_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(shoal_study_slurm_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_study_slurm_tests shoal)
add_test(NAME study.slurm COMMAND shoal_study_slurm_tests)
set_tests_properties(study.slurm PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS "cli;slurm"
                     TIMEOUT 900 RUN_SERIAL TRUE)

# The Python package (python/tests: shoal plot, movie, xdmf, ParaView's reader) on small runs that
# the tests make with this build's shoal.
add_test(NAME python COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
         ${PROJECT_SOURCE_DIR}/python/tests --ignore=${PROJECT_SOURCE_DIR}/python/tests/view
         --ignore=${PROJECT_SOURCE_DIR}/python/tests/test_disk_full.py)
# shoal plot and shoal movie on a full disk (a tmpfs the tests mount: label faults).
add_test(NAME python.faults COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
         ${PROJECT_SOURCE_DIR}/python/tests/test_disk_full.py)
set_tests_properties(python python.faults PROPERTIES
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SHOAL_EXECUTABLE=$<TARGET_FILE:shoal>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;OMP_PROC_BIND=false;SHOAL_PYTHON_BINDINGS=${SHOAL_ENABLE_PYTHON_BINDINGS}"
  LABELS python TIMEOUT 1200)
set_tests_properties(python.faults PROPERTIES LABELS "python;faults" TIMEOUT 600)
# shoal view (python/tests/view): its server without a browser, then its page in headless
# Chromium (skipped, saying why, without node, npm ci's puppeteer-core or the browser).
foreach(part server browser)
  add_test(NAME view.${part} COMMAND ${SHOAL_PYTHON} -m pytest -q -rs -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/python/tests/view/test_view_${part}.py)
  set_tests_properties(view.${part} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SHOAL_EXECUTABLE=$<TARGET_FILE:shoal>;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;OMP_PROC_BIND=false"
    LABELS view TIMEOUT 1200)
endforeach()

# The installed package used by programs of one's own (examples/): install, move, build, run.
add_test(NAME package.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DSOURCE=${PROJECT_SOURCE_DIR}/examples -DPYTHON=${SHOAL_PYTHON}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package-consumer
                 "-DKOKKOS_PREFIX=${CMAKE_PREFIX_PATH}" -DCXX=${CMAKE_CXX_COMPILER}
                 -DCC=${CMAKE_C_COMPILER} -DLAUNCHER=${SHOAL_CCACHE}
                 -DPYTHON_BINDINGS=${SHOAL_ENABLE_PYTHON_BINDINGS}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check.cmake)
set_tests_properties(package.consumer PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS package
                     TIMEOUT 900)

# The configure's check that Kokkos can go into the Python module (cmake/ShoalKokkosShared.cmake),
# on a stand-in Kokkos archive built with and without -fPIC: a few seconds.
add_test(NAME cmake.kokkos_shared
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/cmake/kokkos_shared
                 -DSHOAL_CMAKE_DIR=${PROJECT_SOURCE_DIR}/cmake
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/kokkos-shared "-DGENERATOR=${CMAKE_GENERATOR}"
                 -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/kokkos_shared.cmake)
set_tests_properties(cmake.kokkos_shared PROPERTIES LABELS unit TIMEOUT 300)

# A slice of the paper's reproduction against the paper's values (docs/PAPER.md): a few minutes.
add_executable(shoal_paper_tests paper/test_paper.cpp support/cli_executable.cpp)
target_link_libraries(shoal_paper_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_include_directories(shoal_paper_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_dependencies(shoal_paper_tests shoal)
add_test(NAME paper COMMAND shoal_paper_tests)
set_tests_properties(paper PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS paper TIMEOUT 900)
