#pragma once
/// `shoal sweep STUDY.toml`: runs a study's runs (`shoal run`, then `shoal analyze`, each a child
/// process in the run's folder), K at a time, resumably, and gathers their summaries.
#include <string>
#include <vector>

namespace shoal::study {

struct SweepOptions {
  std::string study;           // the study file
  std::string out;             // the output folder (default: the study's)
  int jobs = 0;                // runs at a time (0: chosen from the cores)
  int threads_per_run = 0;     // OpenMP threads of each run (0: chosen from the cores)
  bool dry_run = false;        // print the runs and the estimate, start nothing
  std::string only;            // a Filter: run only these
  bool summary_only = false;   // write the summary over what is complete, start nothing
  bool slurm = false, submit = false;  // write (and submit) a Slurm job array
  long task = -1;              // run the Slurm array task with this index
  bool quiet = false;
};

/// `shoal sweep ARGS`: parses the words after `sweep` and runs sweep(). Throws UsageError.
int sweep_command(const std::vector<std::string>& args);

/// Runs the sweep. Returns the exit status: 0 every selected run complete, 1 some failed (named
/// on stderr), 2 bad input (nothing started), 130 interrupted (run it again to go on).
int sweep(const SweepOptions& options);

/// Whether this shoal was built with MPI (for `shoal --version`).
bool built_with_mpi();

}  // namespace shoal::study
