#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

#include "shoal/parameters.hpp"

namespace shoal {

/// \brief Everything `shoal run` is told. `given_*` record which options the user set, so that a
/// restart can tell an option that disagrees with its file from one left at its default.
struct RunOptions {
  std::int64_t N = 1000;
  ModelParameters params;
  double T = 10.0;
  std::uint64_t seed = 1;
  std::string init, out = "shoal-run.h5", restart;
  bool overwrite = false;
  std::int64_t save_every = 100;
  std::int64_t checkpoint_every = 0;  // 0: at every saved frame
  std::string backend = "default";    // default | serial | openmp | cuda
  std::string delaunay = "repair";    // repair | rebuild: the same neighbours, so the same run
  bool quiet = false;                 // no progress display
  std::string flow = "auto";          // direct | fmm | auto (direct below a crossover N)
  double flow_tol = 1e-10;            // the FMM's tolerance
  std::string overlap = "auto";       // auto | on | off: the Delaunay alongside the flow (Overlap)

  bool given_N = false, given_I_a = false, given_I_n = false, given_I_f = false,
       given_gamma = false, given_dt = false, given_seed = false, given_save_every = false,
       given_checkpoint_every = false, given_out = false, given_T = false, given_flow = false,
       given_flow_tol = false;
};

/// Bad input: the message names the problem; the exit status is 2 and no file was touched.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Checks the options that need no file (ranges, finiteness). Throws UsageError.
void validate_options(const RunOptions& options);

/// Runs (or continues) a simulation and writes its trajectory. Returns the exit status: 0 done,
/// 1 the state became non-finite, 130 interrupted (resumable with --restart).
/// Throws UsageError on bad input before any file is written. Kokkos must be initialised.
int run(const RunOptions& options);

}  // namespace shoal
