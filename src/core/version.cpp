#include "shoal/core/version.hpp"

#include <Kokkos_Core.hpp>

namespace shoal {

std::string version() { return SHOAL_VERSION_STRING; }

std::string kokkos_configuration() {
  const int v = KOKKOS_VERSION;  // e.g. 30401
  std::string backends;
  auto add = [&](const char* name) { backends += (backends.empty() ? "" : ", ") + std::string(name); };
#ifdef KOKKOS_ENABLE_SERIAL
  add("Serial");
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  add("OpenMP");
#endif
#ifdef KOKKOS_ENABLE_THREADS
  add("Threads");
#endif
#ifdef KOKKOS_ENABLE_CUDA
  add("Cuda");
#endif
  return "Kokkos " + std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." +
         std::to_string(v % 100) + " (" + backends + ")";
}

}  // namespace shoal
