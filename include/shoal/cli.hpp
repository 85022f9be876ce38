#pragma once

namespace shoal {

/// The `shoal` command line: parses, checks, initialises Kokkos and runs. Returns the exit
/// status (0 done, 1 run failed, 2 bad input).
int main_cli(int argc, char** argv);

}  // namespace shoal
