#pragma once
#include "shoal/run/run_options.hpp"
#include "shoal/core/usage_error.hpp"

#include <cstdint>
#include <limits>
#include <string>

namespace shoal {

/// \brief What a run did, as its final line says it (the Python bindings return it as a dict).
struct RunSummary {
  int status = 0;        // run()'s return value
  std::string path;      // the trajectory written or appended to
  bool restart = false;  // appended to a --restart file
  std::int64_t N = 0, steps = 0, frames = 0;  // steps taken now; frames in the file
  double time = 0.0;     // the model time reached
  double mean_polarization = std::numeric_limits<double>::quiet_NaN();  // over the run's frames
  // Over the last 80 % of them, as shoal analyze's polarization_mean_last80 of every frame
  // (NaN where that is no frame).
  double polarization_mean_last80 = std::numeric_limits<double>::quiet_NaN();
  double wall_s = 0.0, ms_per_step = 0.0;
  std::string flow;      // "direct" or "fmm"
};

/// Runs (or continues) a simulation and writes its trajectory. Returns the exit status: 0 done,
/// 1 the state became non-finite, 130 (Ctrl-C) or 143 (SIGTERM) interrupted, resumable with
/// --restart. Throws UsageError on bad input before any file is written. Kokkos must be
/// initialised.
/// Fills summary where given.
int run(const RunOptions& options, RunSummary* summary = nullptr);

}  // namespace shoal
