#pragma once
#include <string>

namespace shoal {

/// shoal's version, e.g. "0.1.0".
std::string version();
/// The Kokkos version and the backends it was built with, e.g. "Kokkos 3.4.1 (Serial, OpenMP)".
std::string kokkos_configuration();

}  // namespace shoal
