#include "shoal/study/sweep.hpp"

#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include "shoal/core/text.hpp"
#include "shoal/run/memory.hpp"
#include "sweep_internal.hpp"

namespace shoal::study {

namespace fs = std::filesystem;
using namespace detail;

namespace {

/// The CPUs this process may use (its affinity, which Slurm and mpirun set), in order.
std::vector<int> usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (::sched_getaffinity(0, sizeof set, &set) == 0)
    for (int c = 0; c < CPU_SETSIZE; ++c)
      if (CPU_ISSET(c, &set)) cpus.push_back(c);
  if (cpus.empty()) cpus.push_back(0);
  return cpus;
}

/// K runs at a time of t threads each. By default one thread per run and one run per core: runs
/// of the paper's sizes gain less from a second thread than from a second run (the Delaunay and
/// the bookkeeping of a step are serial), and runs never share a core.
void choose_slots(const SweepOptions& o, int cores, int& jobs, int& threads) {
  threads = o.threads_per_run > 0 ? o.threads_per_run
            : o.jobs > 0          ? std::max(1, cores / o.jobs)
                                  : 1;
  jobs = o.jobs > 0 ? o.jobs : std::max(1, cores / threads);
}

/// Slot s's CPUs: a block of t of the usable ones, if K t of them exist; else none (unpinned).
Placement placement(const std::vector<int>& cpus, int slot, int jobs, int threads) {
  Placement p;
  p.threads = threads;
  if (std::size_t(jobs) * std::size_t(threads) <= cpus.size())
    p.cpus.assign(cpus.begin() + slot * threads, cpus.begin() + (slot + 1) * threads);
  return p;
}

std::string describe(const Run& run) {
  std::string text;
  for (const KeyInfo& k : study_keys()) {
    const Options& o = k.section == Section::run ? run.run : run.analyze;
    const auto it = o.find(k.key);
    if (it != o.end() && (k.key == "seed" || k.default_value != std::optional<Value>(it->second)))
      text += " " + k.key + "=" + options::display(it->second);
  }
  return text;
}

int dry_run(const fs::path& out, const std::vector<Run>& runs, int jobs, int threads) {
  double total = 0, total_left = 0, largest_bytes = 0;
  std::int64_t steps = 0;
  for (const Run& run : runs) {
    const double cost = estimated_seconds(run);
    const double bytes = estimated_bytes(run);
    largest_bytes = std::max(largest_bytes, bytes);
    // A run begun already: what is left of it (its folder's state, as the sweep would find it).
    const fs::path folder = out / run.name;
    const double left = fs::exists(folder) ? remaining_seconds(run, folder) : cost;
    total += cost;
    total_left += left;
    steps += run.steps;
    std::printf("%s  ~%s%s  ~%s%s\n", folder.string().c_str(), clock_time(cost, true).c_str(),
                left < cost ? (" (" + clock_time(left, true) + " left)").c_str() : "",
                gigabytes(bytes).c_str(), describe(run).c_str());
  }
  std::printf("%zu runs, %lld steps, about %s of one core here%s; about %s on %d job%s of %d "
              "thread%s; at most about %s of memory a run\n",
              runs.size(), static_cast<long long>(steps), clock_time(total, true).c_str(),
              total_left < total ? (" (" + clock_time(total_left, true) + " left)").c_str() : "",
              clock_time(estimated_wall(runs, jobs, threads), true).c_str(), jobs, jobs == 1 ? "" : "s",
              threads, threads == 1 ? "" : "s", gigabytes(largest_bytes).c_str());
  return 0;
}

std::atomic<bool> stop_requested{false};

/// The local sweep: `jobs` worker threads, each taking the next run (largest first) and running
/// it in child processes; the main thread waits for signals and passes them on.
int sweep_local(const fs::path& out, const std::vector<Run>& todo, int jobs, int threads,
                bool quiet) {
  const std::vector<int> cpus = usable_cpus();
  // What is complete and recorded already is counted as done, not queued.
  std::deque<const Run*> queue;
  std::size_t already = 0;
  // What is left of each run: a partial one from its file's checkpoint (the ETA's part of it).
  std::map<const Run*, double> cost;
  for (const Run& r : todo) {
    const fs::path folder = out / r.name;
    if (recorded_complete(folder) && run_state(folder) == RunState::complete) {
      ++already;
    } else {
      queue.push_back(&r);
      cost[&r] = fs::exists(folder) ? remaining_seconds(r, folder) : estimated_seconds(r);
    }
  }
  std::stable_sort(queue.begin(), queue.end(),
                   [&](const Run* a, const Run* b) { return cost[a] > cost[b]; });
  double remaining = 0;
  for (const Run* r : queue) remaining += cost[r];

  std::mutex mutex;
  std::condition_variable finished_cv;
  std::vector<std::string> failed, running;
  std::size_t done = already, active_workers = std::size_t(jobs);
  double estimated_done = 0, wall_done = 0;
  const std::size_t total = todo.size();
  if (already > 0 && !quiet)
    std::fprintf(stderr, "sweep: %zu of %zu runs complete already\n", already, total);
  const auto started = std::chrono::steady_clock::now();
  ChildRegistry children;

  // Signals go to the main thread alone (sigtimedwait below); workers and children are spared.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto progress = [&](const std::string& event) {  // called with the mutex held
    if (quiet) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    // The ETA scales the estimated cost of what is left by how the estimates fared so far.
    const double rate = estimated_done > 0 ? wall_done / estimated_done : 1.0;
    const double eta = remaining * rate / std::max<std::size_t>(1, std::min<std::size_t>(jobs, total - done));
    std::string now;
    for (const std::string& r : running) now += (now.empty() ? "" : ", ") + r;
    std::fprintf(stderr, "sweep: [%zu/%zu] %s; running: %s; %s elapsed, ETA %s\n", done, total,
                 event.c_str(), now.empty() ? "-" : now.c_str(), clock_time(elapsed, true).c_str(),
                 clock_time(eta, true).c_str());
  };

  auto worker = [&](int slot) {
    const Placement p = placement(cpus, slot, jobs, threads);
    while (true) {
      const Run* run = nullptr;
      {
        std::lock_guard<std::mutex> hold(mutex);
        if (queue.empty() || stop_requested) break;
        run = queue.front();
        queue.pop_front();
        running.push_back(run->name);
        progress("starting " + run->name);
      }
      Outcome o;
      try {
        o = execute(out, *run, p, &stop_requested, &children);
      } catch (const std::exception& e) {
        o.ok = false;
        o.stage = "sweep";
        o.exit_status = 1;
        o.message = e.what();
      }
      std::lock_guard<std::mutex> hold(mutex);
      running.erase(std::find(running.begin(), running.end(), run->name));
      remaining -= cost[run];
      if (o.interrupted) {
        progress(run->name + " stopped (resumable)");
        continue;
      }
      ++done;
      if (!o.skipped) {  // how this attempt fared against the estimate of what it had left
        estimated_done += cost[run];
        wall_done += o.attempt_wall_s;
      }
      if (!o.ok) {
        failed.push_back(run->name + " (" + o.stage + ", exit status " +
                         std::to_string(o.exit_status) + ": " + o.message + ")");
        progress(run->name + " FAILED: " + o.message);
      } else {
        char wall[80];
        if (o.wall_s > o.attempt_wall_s + 0.05)
          std::snprintf(wall, sizeof wall, "%.1f s (%.1f s in all, with its earlier attempts)",
                        o.attempt_wall_s, o.wall_s);
        else
          std::snprintf(wall, sizeof wall, "%.1f s", o.attempt_wall_s);
        progress(o.skipped ? run->name + " was complete" : run->name + " done in " + wall);
      }
    }
    std::lock_guard<std::mutex> hold(mutex);
    --active_workers;
    finished_cv.notify_all();
  };

  std::vector<std::thread> workers;
  for (int s = 0; s < jobs; ++s) workers.emplace_back(worker, s);
  int signal_seen = 0;
  std::chrono::steady_clock::time_point stop_asked;
  bool killed = false;
  while (true) {
    {
      std::unique_lock<std::mutex> hold(mutex);
      if (active_workers == 0) break;
    }
    const timespec tick{0, 100'000'000};
    const int sig = sigtimedwait(&signals, nullptr, &tick);
    if ((sig == SIGINT || sig == SIGTERM) && !signal_seen) {
      // The runs checkpoint where they are (within a step) and stop. Slurm's time limit and
      // scancel send SIGTERM to every process of the task and SIGKILL after its KillWait
      // (30 s by default): the runs, the sweep's records and its summary are done by then.
      signal_seen = sig;
      stop_requested = true;
      stop_asked = std::chrono::steady_clock::now();
      children.signal(SIGTERM);
      std::fprintf(stderr, "sweep: stopping: the runs checkpoint where they are (again to kill "
                           "them: they resume from their last checkpoint)\n");
    } else if (signal_seen && !killed &&
               (sig == SIGINT || sig == SIGTERM ||
                std::chrono::steady_clock::now() - stop_asked > std::chrono::seconds(20))) {
      // A second signal, or runs that did not stop within 20 s (under a KillWait of 30 s).
      killed = true;
      children.signal(SIGKILL);
    }
    if (killed) children.signal(SIGKILL);  // a run started as the stop came
  }
  for (std::thread& w : workers) w.join();
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);

  if (!failed.empty()) {
    std::fprintf(stderr, "sweep: %zu run%s failed:\n", failed.size(), failed.size() == 1 ? "" : "s");
    for (const std::string& f : failed) std::fprintf(stderr, "  %s\n", f.c_str());
  }
  if (signal_seen) {
    std::fprintf(stderr, "sweep: interrupted; run the same command again to go on\n");
    return 130;
  }
  return failed.empty() ? 0 : 1;
}

}  // namespace

int sweep(const SweepOptions& o) {
  try {
    if (o.jobs < 0 || o.threads_per_run < 0)
      throw StudyError("--jobs and --threads-per-run must be at least 1");
    if (o.submit && !o.slurm) throw StudyError("--submit needs --slurm");
    const Study study = read_study(o.study);
    const fs::path out = o.out.empty() ? study.out : fs::path(o.out);
    const std::vector<Run> runs = keep_former_defaults(out, study, expand(study), o.quiet);
    const Filter filter(o.only);
    std::vector<Run> todo;
    for (const Run& r : runs)
      if (filter.accepts(r)) todo.push_back(r);
    if (todo.empty() && !filter.empty())
      throw StudyError("--only '" + o.only + "' matches none of the study's " +
                       std::to_string(runs.size()) + " runs");
    int jobs = 0, threads = 0;
    choose_slots(o, int(usable_cpus().size()), jobs, threads);
    if (o.dry_run) return dry_run(out, todo, jobs, threads);

    // Under mpirun, rank 0 alone checks and makes the folder (sweep_mpi).
    if (under_mpi() && !o.summary_only && !o.slurm && o.task < 0)
      return sweep_mpi(out, study, runs, todo, o);
    open_study_folder(out, study, runs, !o.summary_only);
    if (o.summary_only) {
      if (!fs::exists(out)) throw StudyError("output folder '" + out.string() + "' does not exist");
      write_summary(out, study, runs, o.quiet);
      return 0;
    }
    if (o.slurm) return write_slurm(out, study, todo, o);
    if (o.task >= 0) {
      std::vector<Run> mine;
      for (const std::string& name : slurm_task_runs(out, o.task)) {
        const auto r = std::find_if(runs.begin(), runs.end(), [&](const Run& x) { return x.name == name; });
        if (r == runs.end())
          throw StudyError("--task " + std::to_string(o.task) + ": run '" + name +
                           "' of the job array is not in the study as it is now: write the " +
                           "array again with --slurm");
        mine.push_back(*r);
      }
      // A task runs its runs one after another on the CPUs Slurm gave it.
      const int task_threads = o.threads_per_run > 0 ? o.threads_per_run : int(usable_cpus().size());
      const int status = sweep_local(out, mine, 1, task_threads, o.quiet);
      write_summary(out, study, runs, o.quiet);
      return status;
    }
    const int status = sweep_local(out, todo, jobs, threads, o.quiet);
    if (status != 130) write_summary(out, study, runs, o.quiet);
    return status;
  } catch (const UsageError& e) {  // StudyError, and the options model's
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 2;
  }
}

}  // namespace shoal::study
