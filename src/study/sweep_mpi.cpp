// `mpirun -n R shoal sweep STUDY`: the ranks of one allocation share the runs through a dynamic
// queue. Rank 0 hands out the next run (largest first) to whichever rank asks, and runs runs
// itself on a thread of its own; each rank runs its runs as child processes with its own CPUs.
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

#ifdef SHOAL_HAVE_MPI
#include <mpi.h>
#endif

#include "sweep_internal.hpp"

namespace shoal::study {

bool built_with_mpi() {
#ifdef SHOAL_HAVE_MPI
  return true;
#else
  return false;
#endif
}

namespace detail {

bool under_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"}) {
    const char* s = std::getenv(v);
    if (s && std::atoi(s) > 1) return true;
  }
  return false;
}

#ifndef SHOAL_HAVE_MPI

int sweep_mpi(const fs::path&, const Study&, const std::vector<Run>&, const std::vector<Run>&,
              const SweepOptions&) {
  throw StudyError("this shoal was built without MPI (see shoal --version): run the sweep "
                   "without mpirun, or rebuild with MPI (libopenmpi-dev)");
}

#else

namespace {

constexpr int tag_ask = 1, tag_run = 2;

int rank_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

}  // namespace

int sweep_mpi(const fs::path& out, const Study& study, const std::vector<Run>& all,
              const std::vector<Run>& todo, const SweepOptions& o) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  Placement p;
  p.threads = o.threads_per_run > 0 ? o.threads_per_run : rank_cpus();
  // Rank 0 checks the output folder and makes it; on a bad one every rank stops with status 2.
  int ready = 1;
  if (rank == 0) {
    try {
      open_study_folder(out, study, all, true);
    } catch (const StudyError& e) {
      std::fprintf(stderr, "shoal: error: %s\n", e.what());
      ready = 0;
    }
  }
  MPI_Bcast(&ready, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ready) {
    MPI_Finalize();
    return 2;
  }

  // Every rank expanded the same study, so a run is named by its index in `todo`.
  std::vector<std::size_t> order(todo.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return estimated_seconds(todo[a]) > estimated_seconds(todo[b]);
  });
  // An answer to a rank: {ok, failed} of its last run (the first ask: {-1, 0}).
  int failures = 0;
  if (rank == 0) {
    std::mutex mutex;
    std::size_t next = 0, done = 0;
    auto take = [&]() -> long {
      std::lock_guard<std::mutex> hold(mutex);
      return next < order.size() ? long(order[next++]) : -1L;
    };
    auto report = [&](const std::string& who, const std::string& name, bool ok) {
      std::lock_guard<std::mutex> hold(mutex);
      ++done;
      failures += !ok;
      if (!o.quiet)
        std::fprintf(stderr, "sweep: [%zu/%zu] %s %s on %s\n", done, todo.size(), name.c_str(),
                     ok ? "done" : "FAILED", who.c_str());
    };
    std::thread own([&] {  // rank 0's own share: no MPI calls here
      for (long i; (i = take()) >= 0;) {
        const Outcome r = execute(out, todo[std::size_t(i)], p);
        report("rank 0", todo[std::size_t(i)].name, r.ok);
      }
    });
    int stopped = 0;
    std::vector<long> given(std::size_t(size), -1);
    while (stopped < size - 1) {
      int waiting = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, tag_ask, MPI_COMM_WORLD, &waiting, &status);
      if (!waiting) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      int result = 0;
      MPI_Recv(&result, 1, MPI_INT, status.MPI_SOURCE, tag_ask, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      const long last = given[std::size_t(status.MPI_SOURCE)];
      if (last >= 0)
        report("rank " + std::to_string(status.MPI_SOURCE), todo[std::size_t(last)].name, result == 1);
      long i = take();
      given[std::size_t(status.MPI_SOURCE)] = i;
      MPI_Send(&i, 1, MPI_LONG, status.MPI_SOURCE, tag_run, MPI_COMM_WORLD);
      if (i < 0) ++stopped;
    }
    own.join();
    write_summary(out, study, all, o.quiet);
  } else {
    int result = -1;
    while (true) {
      MPI_Send(&result, 1, MPI_INT, 0, tag_ask, MPI_COMM_WORLD);
      long i = -1;
      MPI_Recv(&i, 1, MPI_LONG, 0, tag_run, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (i < 0) break;
      result = execute(out, todo[std::size_t(i)], p).ok ? 1 : 0;
    }
  }
  MPI_Bcast(&failures, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Finalize();
  if (rank == 0 && failures > 0)
    std::fprintf(stderr, "sweep: %d run%s failed (see each run's status.json and run.log)\n",
                 failures, failures == 1 ? "" : "s");
  return failures > 0 ? 1 : 0;
}

#endif

}  // namespace detail
}  // namespace shoal::study
