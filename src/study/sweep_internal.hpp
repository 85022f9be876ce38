#pragma once
// The parts of `shoal sweep` that its local, MPI and Slurm drivers share.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "shoal/analyze/analyze.hpp"
#include "shoal/run/run_options.hpp"
#include "shoal/study/study.hpp"
#include "shoal/study/sweep.hpp"

namespace shoal::study::detail {

namespace fs = std::filesystem;

/// The keys a study may set: the config keys of `shoal run` and `shoal analyze` (their one
/// description, run_options() and analyze_options()), less the paths and flags the sweep sets
/// itself; in the options' order, `seed` last (the order of folder names and summary columns).
enum class Section { run, analyze };
struct KeyInfo {
  std::string key;
  Section section;
  options::Kind kind;
  std::optional<Value> default_value;  // none: absent unless set (e.g. analyze's `from`)
  std::vector<std::string> aliases;    // other names of the key (I_a for Ia): the options'
};
const std::vector<KeyInfo>& study_keys();
/// The key's entry, or nullptr; an alias (I_a) gives its key's (Ia), whose name the study uses.
const KeyInfo* find_key(const std::string& key);
/// Keys the sweep sets itself (out, overwrite, quiet, restart, init, ...): a study may not.
bool managed_key(const std::string& key);

/// A run's options as `shoal run` and `shoal analyze` hold them, each key checked and the whole
/// validated by their own code (run_options_from, analyze_options_from); out = run.h5, as the
/// sweep runs it in the run's folder. Throws UsageError.
std::pair<RunOptions, analysis::AnalyzeOptions> resolve(const Run& run);
/// The run's config.toml (config_toml of resolve(run)): every option it runs with.
std::string config_text(const Run& run);
/// A section's options before a grid's values: the defaults, then the study's [run] or [analyze].
Options baseline(const Study& study, Section section);

/// Where a run stands, read from its folder (the trajectory file itself decides).
enum class RunState {
  absent,     // no run.h5: start it
  partial,    // run.h5 short of its end (killed, or failed): finish it with --restart
  simulated,  // run.h5 complete, its analysis missing or stale: analyse it
  complete    // run.h5 complete and analysed
};
RunState run_state(const fs::path& folder);
/// Whether the folder's status.json records the run as complete.
bool recorded_complete(const fs::path& folder);

/// The record a finished attempt leaves in the run's folder (status.json).
struct Outcome {
  bool ok = false;
  std::string stage;        // "run" or "analyze": where it stopped
  int exit_status = 0;      // the child's exit status, or 128 + signal
  std::string message;      // the last line the child printed, on failure
  double wall_s = 0;        // the run's wall time over all its attempts, run and analysis
  double attempt_wall_s = 0; // this attempt's alone
  // This attempt's CPU seconds (user + system) of `shoal run` and of `shoal analyze`, -1 where
  // the stage did not run: what the cost model (cost.cpp) predicts, whatever else shares the cores.
  double run_cpu_s = -1;
  double analyze_cpu_s = -1;
  bool interrupted = false; // stopped by SIGINT/SIGTERM: not recorded, resumable
  bool skipped = false;     // it was complete already
};

/// How a run's child processes run: threads, CPUs (empty: unpinned), the shoal executable.
struct Placement {
  int threads = 1;
  std::vector<int> cpus;
};

/// The runs as the study's folder was made: a key whose default has changed since (flow-tol: 1e-10,
/// now shoal::default_flow_tolerance), which the study leaves unset and whose run folders hold
/// the former default, keeps that value in every run of the study (a study sums its flow one way
/// throughout), saying so unless quiet.
std::vector<Run> keep_former_defaults(const fs::path& out, const Study& study,
                                      std::vector<Run> runs, bool quiet);

/// The output folder: checked (another study's folder, or a run folder whose config.toml differs
/// from the run's, is a StudyError) and created with its marker if new.
void open_study_folder(const fs::path& out, const Study& study, const std::vector<Run>& runs,
                       bool create);

/// Locks a run's folder (flock on config.toml, writing config.toml first if new) for this process
/// and the children it starts; removes what killed writers left (*.tmp-*). Returns the fd.
int lock_run(const fs::path& folder, const Run& run);
void unlock_run(int fd);

/// A child process of this shoal (args after the executable) in `folder`, its output appended to
/// folder/run.log, holding lock_fd, placed as asked. Returns its pid.
int spawn(const std::vector<std::string>& args, const fs::path& folder, const Placement& p,
          int lock_fd);
/// The status of a child as the sweep records it: exit status, or 128 + the signal.
int exit_status_of(int wait_status);
/// The child's error line in folder/run.log from byte `from` on, else (unless errors_only) its
/// last non-empty line.
std::string last_log_line(const fs::path& folder, long from, bool errors_only = false);
long log_size(const fs::path& folder);

/// The children running now, so that a stop can be passed on to them: SIGTERM, on which a run
/// checkpoints where it is and an analysis stops; SIGKILL for one that does not stop in time.
class ChildRegistry {
 public:
  void add(int pid);
  void remove(int pid);
  void signal(int sig);

 private:
  std::mutex mutex_;
  std::set<int> pids_;
};

/// Takes one run as far as it goes, blocking, in child processes: lock its folder, start it or
/// finish it (--restart), analyse it, record the outcome (status.json). With *stop set, starts
/// nothing more and reports an interruption (not recorded).
Outcome execute(const fs::path& out, const Run& run, const Placement& p,
                const std::atomic<bool>* stop = nullptr, ChildRegistry* children = nullptr);
void write_outcome(const fs::path& folder, const Outcome& o);

/// summary.csv, summary.json and table.md over every run of the study (complete or not); unless
/// quiet, says where they are (stderr).
void write_summary(const fs::path& out, const Study& study, const std::vector<Run>& runs,
                   bool quiet);

/// The estimated cost of a run on one thread of this machine, in seconds (cost.cpp).
double estimated_seconds(const Run& run);
/// The same from step steps_done on, the analysis whole; without simulate the analysis alone.
double estimated_seconds(const Run& run, std::int64_t steps_done, bool simulate);
/// What is left of the run in its folder: the whole run if absent, from the file's checkpoint if
/// partial, the analysis if simulated, nothing if complete.
double remaining_seconds(const Run& run, const fs::path& folder);
/// The estimated peak memory of the run's `shoal run`, in bytes (shoal/run/memory.hpp).
double estimated_bytes(const Run& run);
/// The wall time of runs on `jobs` slots of `threads` each, largest first.
double estimated_wall(const std::vector<Run>& runs, int jobs, int threads);

/// Slurm: the job array script and its task list; --task runs one task's runs.
int write_slurm(const fs::path& out, const Study& study, const std::vector<Run>& runs,
                const SweepOptions& options);
std::vector<std::string> slurm_task_runs(const fs::path& out, long task);

/// MPI: true if this process runs under mpirun with more than one rank.
bool under_mpi();
/// Shares the runs among the ranks (rank 0 hands them out); returns the exit status (all ranks).
int sweep_mpi(const fs::path& out, const Study& study, const std::vector<Run>& all,
              const std::vector<Run>& todo, const SweepOptions& options);

}  // namespace shoal::study::detail
