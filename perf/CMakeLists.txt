find_package(benchmark REQUIRED)

# The flow kernel (ns per pair), the FMM (points per second, bench_fmm.cpp), whole steps split
# into their parts (ms per step), HDBSCAN of a frame (points per second), C(r) of a frame and the
# turning delays (bench_analysis.cpp), the Delaunay repaired against rebuilt (ms per step), and
# the memory's bandwidth and latency-bound throughput at each thread count (bench_memory.cpp).
add_executable(shoal_bench bench_main.cpp bench_flow.cpp bench_fmm.cpp bench_step.cpp
                           bench_hdbscan.cpp bench_analysis.cpp bench_delaunay.cpp
                           bench_memory.cpp)
target_link_libraries(shoal_bench PRIVATE shoal::shoal benchmark::benchmark
                                          OpenMP::OpenMP_CXX)
# The flags the figures were compiled with, in each result's context (perf/tables.py names them).
string(TOUPPER "${CMAKE_BUILD_TYPE}" shoal_bench_config)
set(shoal_bench_flags "${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${shoal_bench_config}}")
if(SHOAL_NATIVE)
  string(APPEND shoal_bench_flags " -march=native")
endif()
string(REGEX REPLACE " +" " " shoal_bench_flags "${shoal_bench_flags}")
target_compile_definitions(shoal_bench PRIVATE "SHOAL_BENCH_CXX_FLAGS=\"${shoal_bench_flags}\"")

if(SHOAL_ENABLE_TESTS)
  add_test(NAME bench.smoke
           COMMAND shoal_bench "--benchmark_filter=^(flow|whole_step|hdbscan|correlation|delaunay)[^/]*/1000/|^turn_delays/100/|^memory_chase/1/"
                   --benchmark_min_time=0.01)
  set_tests_properties(bench.smoke PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false" LABELS perf)
  # The FMM's near field against the direct sum at 1000 fish (flow_fmm_near, also in the smoke
  # above): fails where the near field costs 1.5 times the direct sum's time per pair or more
  # (1.2 measured; 1.95 when its inner loop lost half its SIMD width). One thread: on a busy
  # machine the fastest of its iterations is then steady to 1 %, at two it is not.
  add_test(NAME bench.near-field
           COMMAND shoal_bench "--benchmark_filter=^flow_fmm_near<Kokkos::OpenMP>/1000/")
  set_tests_properties(bench.near-field PROPERTIES
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_PROC_BIND=false" LABELS perf
    PASS_REGULAR_EXPRESSION "near_over_direct=(0\\.[0-9]+|1|1\\.[0-4][0-9]*)\n")
  # perf/thread-scaling.sh with two programs (the same one twice) and one round: each gets its
  # 2-thread line with a speed-up.
  add_test(NAME bench.thread-scaling
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/thread-scaling.sh -b $<TARGET_FILE:shoal_bench>
                   -b $<TARGET_FILE:shoal_bench> -r 1 -m 0.01 "^memory_chase/1/1")
  set_tests_properties(bench.thread-scaling PROPERTIES LABELS perf
    PASS_REGULAR_EXPRESSION "2 threads: [^\n]*speed-up [0-9.]+x.*2 threads: [^\n]*speed-up [0-9.]+x")
endif()

# The FMM's measured error against the direct sum, order by order (fmm_accuracy.cpp): the data
# behind fmm_order_for's calibration.
add_executable(shoal_fmm_accuracy fmm_accuracy.cpp)
target_link_libraries(shoal_fmm_accuracy PRIVATE shoal::shoal)

if(SHOAL_ENABLE_TESTS)
  # perf/side-by-side.sh with one program as both builds, the same benchmark (FILTER_B `same`):
  # a row per figure with its ratio.
  add_test(NAME bench.side-by-side
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/side-by-side.sh -r 2 -m 0.01
                   $<TARGET_FILE:shoal_bench> "^whole_step<Kokkos::Serial>/1000/"
                   $<TARGET_FILE:shoal_bench> same)
  set_tests_properties(bench.side-by-side PROPERTIES LABELS perf
    PASS_REGULAR_EXPRESSION "whole_step<Kokkos::Serial>/1000 \\| ms \\| [0-9.]+ \\| [0-9.]+ \\| [0-9.]+ \\|.*flow_ms")
  # perf/run-benchmarks.sh at 1,000 fish into a scratch folder, and perf/tables.py's tables of it
  # against the JSON (the documentation's performance tables are made by the same code).
  add_test(NAME bench.tables COMMAND ${SHOAL_PYTHON} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/test_tables.py)
  set_tests_properties(bench.tables PROPERTIES
    ENVIRONMENT "SHOAL_BENCH=$<TARGET_FILE:shoal_bench>;PYTHONDONTWRITEBYTECODE=1" LABELS perf
    TIMEOUT 600)
endif()
