// Kokkos started and stopped for a command: the one file of the command line that includes
// Kokkos, so that the rest of it (and toml++, which nvcc cannot parse) compiles on the host.
#include <cstdlib>
#include <string>
#include <vector>

#include <Kokkos_Core.hpp>

#include "cli.hpp"

namespace shoal {

KokkosSession::KokkosSession(const options::CommandLine& line) {
  // Kokkos warns when OMP_PROC_BIND is unset. The OpenMP runtime has read its environment
  // already, so this changes no binding: it states the one in force (none, or true where
  // OMP_PLACES is set). Unbound is right where several runs share a machine (a sweep).
  if (std::getenv("OMP_PROC_BIND") == nullptr)
    setenv("OMP_PROC_BIND", std::getenv("OMP_PLACES") ? "true" : "false", 0);
  std::vector<std::string> words{"shoal"};
  // Kokkos 3.7 renamed --kokkos-threads, and Kokkos 4 no longer knows the old name.
#if KOKKOS_VERSION >= 30700
  const std::string threads_flag = "--kokkos-num-threads=";
#else
  const std::string threads_flag = "--kokkos-threads=";
#endif
  if (line.kokkos_threads > 0) words.push_back(threads_flag + std::to_string(line.kokkos_threads));
  words.insert(words.end(), line.kokkos.begin(), line.kokkos.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  int argc = int(argv.size());
  argv.push_back(nullptr);
  Kokkos::initialize(argc, argv.data());
}

KokkosSession::~KokkosSession() { Kokkos::finalize(); }

}  // namespace shoal
