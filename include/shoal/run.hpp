#pragma once
#include "shoal/options/run_options.hpp"
#include "shoal/usage_error.hpp"

namespace shoal {

/// Runs (or continues) a simulation and writes its trajectory. Returns the exit status: 0 done,
/// 1 the state became non-finite, 130 (Ctrl-C) or 143 (SIGTERM) interrupted, resumable with
/// --restart. Throws UsageError on bad input before any file is written. Kokkos must be
/// initialised.
int run(const RunOptions& options);

}  // namespace shoal
