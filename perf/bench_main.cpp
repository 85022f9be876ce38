// One main for the benchmarks: Kokkos is initialised once, and its configuration is recorded in
// the benchmark context so that a figure always says what made it.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>

#include "shoal/core/version.hpp"

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("shoal", shoal::version());
  benchmark::AddCustomContext("kokkos", shoal::kokkos_configuration());
#ifdef KOKKOS_ENABLE_OPENMP
  benchmark::AddCustomContext("openmp_threads", std::to_string(Kokkos::OpenMP().concurrency()));
#endif
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
