// `shoal sweep --slurm` against a real single-node Slurm (scripts/cluster/slurm-cluster.sh): the
// same files as a local sweep, and its failures: a time limit, a scancel, a lost node, slurmd.
#include "sweep_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using namespace shoal::test;

/// The project's script that starts and stops a single-node Slurm.
std::string slurm_cluster() { return std::string(shoal::test::source_folder()) + "/scripts/cluster/slurm-cluster.sh"; }

/// A single-node Slurm for one test (scripts/cluster/slurm-cluster.sh), stopped when it goes.
class SlurmSweep : public Sweep {
 protected:
  void SetUp() override {
    Sweep::SetUp();
    if (geteuid() != 0 || std::system("command -v slurmctld slurmd munged sbatch >/dev/null") != 0)
      GTEST_SKIP() << "needs root and Debian's slurm-wlm and munge (.ci/run installs them)";
    // The cluster's folder: short, since munge's socket path must fit in 108 bytes.
    char scratch[] = "/tmp/shoal-slurm-XXXXXX";
    ASSERT_NE(mkdtemp(scratch), nullptr);
    cluster_ = scratch;
    env_ = ". '" + cluster_ + "/env.sh' && ";
    const std::string up = "timeout -k 5 60 " + slurm_cluster() + " start '" + cluster_ + "' > '" +
                           path("cluster.log") + "' 2>&1";
    ASSERT_EQ(std::system(up.c_str()), 0) << read(path("cluster.log"));
  }
  void TearDown() override {
    if (!cluster_.empty()) {
      const std::string down = slurm_cluster() + " stop '" + cluster_ + "' >> '" +
                               path("cluster.log") + "' 2>&1; rm -rf '" + cluster_ + "'";
      std::system(down.c_str());
    }
    Sweep::TearDown();
  }

  /// `shoal sweep ARGS --slurm --submit` with the cluster's environment (and `env`, VAR=value
  /// ...): its job id, or "" (the output in submit.log).
  std::string submit(const std::string& args, const std::string& env = "") const {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env_ + "env " + env +
                            " timeout 60 " + shoal_executable() + " sweep " + args +
                            " --slurm --submit > submit.log 2>&1";
    if (std::system(cmd.c_str()) != 0) return "";
    const std::string submitted = read(path("submit.log"));
    const std::size_t at = submitted.find("submitted job ");
    if (at == std::string::npos) return "";
    return submitted.substr(at + 14, submitted.find('\n', at) - at - 14);
  }
  /// A Slurm command's output (squeue, scancel, scontrol ...), under timeout.
  /// A Slurm command's output (at most 10 s); its exit status into *status where asked.
  std::string slurm(const std::string& command, int* status = nullptr) const {
    const std::string cmd = env_ + "timeout 10 " + command + " > '" + path("slurm.txt") + "' 2>&1";
    const int waited = std::system(cmd.c_str());
    if (status) *status = WIFEXITED(waited) ? WEXITSTATUS(waited) : -1;
    return read(path("slurm.txt"));
  }
  /// The states of the job's tasks in the queue ("RUNNING", "PENDING" ...), "" once it left,
  /// "unknown" where squeue did not answer (a busy slurmctld, or the 10 s ran out: its output is
  /// then empty, which must not read as a job that left).
  std::string job_state(const std::string& job) const {
    int status = 0;
    const std::string queue = slurm("squeue -h -o %T -j " + job, &status);
    if (queue.find("Invalid job id") != std::string::npos) return "";
    if (status != 0) return "unknown";
    const std::size_t first = queue.find_first_not_of(" \n");
    return first == std::string::npos ? "" : queue.substr(first, queue.find_last_not_of(" \n") - first + 1);
  }
  /// Waits until `done()` holds, checking every 0.25 s, at most `seconds`: whether it held.
  template <class Done>
  static bool wait_until(Done done, double seconds) {
    for (int i = 0; i < int(seconds * 4); ++i) {
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    return done();
  }
  bool wait_gone(const std::string& job, double seconds) const {
    return wait_until([&] { return job_state(job).empty(); }, seconds);
  }
  /// The cluster's scripts/cluster/slurm-cluster.sh ACTION.
  int cluster(const std::string& action) const {
    const std::string cmd = slurm_cluster() + " " + action + " '" + cluster_ + "' >> '" +
                            path("cluster.log") + "' 2>&1";
    return std::system(cmd.c_str());
  }
  /// The runs' names in the job array's tasks.txt, in order.
  std::vector<std::string> task_runs(const std::string& study) const {
    std::vector<std::string> names;
    std::istringstream in(read(path(study + "/slurm/tasks.txt")));
    for (std::string name; in >> name;) names.push_back(name);
    return names;
  }
  /// Every row's run and status in summary.csv, "run=status" each.
  std::multiset<std::string> summary_statuses(const fs::path& csv) const {
    std::multiset<std::string> out;
    for (const auto& row : summary_rows(csv)) out.insert(row.at("run") + "=" + row.at("status"));
    return out;
  }

  std::string cluster_, env_;
};

TEST_F(SlurmSweep, Slurm_single_node_cluster_gives_the_same_files_as_a_local_sweep) {
  write("study.toml", small_study);
  ASSERT_EQ(shoal("sweep study.toml --out local --quiet").status, 0);
  const std::string job = submit("study.toml --out slurm");
  ASSERT_FALSE(job.empty()) << read(path("submit.log"));
  // Wait for the array to leave the queue (at most 2 minutes; it takes seconds).
  ASSERT_TRUE(wait_gone(job, 120)) << slurm("squeue") << read(path("cluster.log"));
  for (const auto& e : fs::directory_iterator(path("slurm/slurm")))
    if (e.path().extension() == ".log") EXPECT_EQ(read(e.path()).find("error"), std::string::npos) << read(e.path());
  fs::remove_all(path("slurm/slurm"));  // the job script and logs: what only a Slurm sweep has
  expect_same_files(path("local"), path("slurm"));
}

// Two small runs done already, by a local sweep, and one of about 8 s: the job array holds that
// one alone; cancelled (scancel: SIGTERM to every process of the task, SIGKILL after KillWait)
// once it is under way, it checkpoints where it is, and the next submission finishes it from
// there, with the same files as a sweep never stopped.
TEST_F(SlurmSweep, Slurm_a_cancelled_task_checkpoints_and_the_next_submission_finishes_it) {
  write("study.toml", "name = 'cancelled'\n[run]\nsave-every = 100000\n[[grid]]\nN = 100\nT = 2\n"
                      "seeds = 2\n[[grid]]\nN = 200\nT = 400\n");
  ASSERT_EQ(shoal("sweep study.toml --out local --quiet").status, 0);
  ASSERT_EQ(shoal("sweep study.toml --out slurm --only N=100 --quiet").status, 0);
  const std::string job = submit("study.toml --out slurm");
  ASSERT_FALSE(job.empty()) << read(path("submit.log"));
  EXPECT_EQ(task_runs("slurm"), std::vector<std::string>{"N200_T400_seed1"})
      << read(path("slurm/slurm/tasks.txt"));
  // While it is queued or running, the folder's array is not written or submitted again.
  const std::string tasks = read(path("slurm/slurm/tasks.txt"));
  EXPECT_EQ(submit("study.toml --out slurm"), "");
  EXPECT_NE(read(path("submit.log")).find("is still queued or running (" + job), std::string::npos)
      << read(path("submit.log"));
  EXPECT_EQ(read(path("slurm/slurm/tasks.txt")), tasks);
  // Its frames are at steps 0 and 40000 alone (save-every 100000): the checkpoint between them
  // is the one SIGTERM asks for.
  const fs::path run = path("slurm/N200_T400_seed1");
  const auto under_way = [&] {
    return read(run / "run.log").find("\nstep ") != std::string::npos;
  };
  ASSERT_TRUE(wait_until(under_way, 60)) << read(run / "run.log") << slurm("squeue");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  slurm("scancel " + job);
  ASSERT_TRUE(wait_gone(job, 60)) << slurm("squeue");
  const std::string log = read(run / "run.log");
  long long stopped_at = -1;
  const std::size_t said = log.find("shoal: interrupted (SIGTERM) at step ");
  ASSERT_NE(said, std::string::npos) << log;
  stopped_at = std::atoll(log.c_str() + said + 37);
  EXPECT_NE(log.find("checkpoint written", said), std::string::npos) << log;
  EXPECT_GT(stopped_at, 0);
  EXPECT_LT(stopped_at, 40000);
  EXPECT_EQ(checkpoint_step(run / "run.h5"), stopped_at);
  EXPECT_EQ(nlohmann::json::parse(read(run / "status.json"))["status"], "interrupted");
  // The summary the cancelled task wrote: each run once, the cancelled one pending.
  EXPECT_EQ(summary_statuses(path("slurm/summary.csv")),
            (std::multiset<std::string>{"N100_T2_seed1=complete", "N100_T2_seed2=complete",
                                        "N200_T400_seed1=pending"}));
  // Submitted again: that run alone, restarted from its checkpoint.
  const std::string again = submit("study.toml --out slurm");
  ASSERT_FALSE(again.empty()) << read(path("submit.log"));
  EXPECT_EQ(task_runs("slurm"), std::vector<std::string>{"N200_T400_seed1"});
  ASSERT_TRUE(wait_gone(again, 120)) << slurm("squeue");
  const std::string resumed = read(run / "run.log");
  EXPECT_NE(resumed.find("sweep: shoal run --restart run.h5", said), std::string::npos) << resumed;
  EXPECT_EQ(summary_statuses(path("slurm/summary.csv")),
            (std::multiset<std::string>{"N100_T2_seed1=complete", "N100_T2_seed2=complete",
                                        "N200_T400_seed1=complete"}));
  fs::remove_all(path("slurm/slurm"));
  expect_same_files(path("local"), path("slurm"));
}

// A run of at least 2.5 min on this machine (200 fish, at least 800,000 steps, as many as a
// short run's rate says; a checkpoint every 1,000; a small run of the study done already,
// locally, so not in the array), in a task of a 1-minute limit (SBATCH_TIMELIMIT wins over the
// script's --time): Slurm ends it 60-90 s in (it looks at the limits every 30 s) with SIGTERM,
// then SIGKILL after KillWait. The run checkpoints where it is; the next submission, without
// that limit, goes on from there.
TEST_F(SlurmSweep,
       Slurm_a_task_past_its_time_limit_checkpoints_and_the_next_submission_resumes_it) {
  const auto began = std::chrono::steady_clock::now();
  ASSERT_EQ(shoal("run --N 200 --T 200 --save-every 1000 --out rate.h5 --quiet",
                  "OMP_NUM_THREADS=1").status, 0);
  const double per_step =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count() / 20000;
  const long long steps = std::max(800000LL, static_cast<long long>(150 / per_step) / 1000 * 1000);
  write("study.toml", "name = 'limited'\n[run]\nT = " + std::to_string(steps / 100) +
                          "\nsave-every = 1000\n[[grid]]\nN = 200\n[[grid]]\nN = 100\nT = 2\n");
  ASSERT_EQ(shoal("sweep study.toml --out limited --only N=100 --quiet").status, 0);
  const std::string job = submit("study.toml --out limited", "SBATCH_TIMELIMIT=1");
  ASSERT_FALSE(job.empty()) << read(path("submit.log"));
  EXPECT_EQ(task_runs("limited"), std::vector<std::string>{"N200_seed1"});
  ASSERT_TRUE(wait_gone(job, 200)) << slurm("squeue");
  const fs::path run = path("limited/N200_seed1");
  const std::string task_log = read(path("limited/slurm/task-0.log"));
  ASSERT_NE(task_log.find("DUE TO TIME LIMIT"), std::string::npos)
      << "the run ended before its task's time limit (a faster machine: make it longer)\n"
      << task_log;
  const std::string log = read(run / "run.log");
  const std::size_t said = log.find("shoal: interrupted (SIGTERM) at step ");
  ASSERT_NE(said, std::string::npos) << task_log << log;
  EXPECT_NE(log.find("checkpoint written", said), std::string::npos) << log;
  const long long stopped_at = std::atoll(log.c_str() + said + 37);
  EXPECT_GT(stopped_at, 0);
  EXPECT_EQ(checkpoint_step(run / "run.h5"), stopped_at);
  const auto first = nlohmann::json::parse(read(run / "status.json"));
  EXPECT_EQ(first["status"], "interrupted") << first;
  EXPECT_EQ(summary_statuses(path("limited/summary.csv")),
            (std::multiset<std::string>{"N200_seed1=pending", "N100_T2_seed1=complete"}));
  // Submitted again: the run goes on from its checkpoint (its first progress line is past it).
  // Its end is the cancelled test's; here the second task is cancelled in turn, which a loaded
  // machine's minutes of the rest of the run would otherwise take.
  const std::string again = submit("study.toml --out limited");
  ASSERT_FALSE(again.empty()) << read(path("submit.log"));
  EXPECT_EQ(task_runs("limited"), std::vector<std::string>{"N200_seed1"});
  long long from = -1;
  const auto resumed_from = [&] {
    const std::string resumed = read(run / "run.log");
    const std::size_t restart = resumed.find("sweep: shoal run --restart run.h5", said);
    if (restart == std::string::npos) return false;
    const std::size_t step = resumed.find("\nstep ", restart);
    return step != std::string::npos &&
           std::sscanf(resumed.c_str() + step, "\nstep %lld/", &from) == 1;
  };
  ASSERT_TRUE(wait_until(resumed_from, 120)) << read(run / "run.log") << slurm("squeue");
  EXPECT_GT(from, stopped_at);
  slurm("scancel " + again);
  ASSERT_TRUE(wait_gone(again, 60)) << slurm("squeue");
  EXPECT_GE(checkpoint_step(run / "run.h5"), from);
  // The summary still has the run once, pending, and its wall time counts both attempts.
  EXPECT_EQ(summary_statuses(path("limited/summary.csv")),
            (std::multiset<std::string>{"N200_seed1=pending", "N100_T2_seed1=complete"}));
  const auto status = nlohmann::json::parse(read(run / "status.json"));
  EXPECT_EQ(status["status"], "interrupted") << status;
  EXPECT_GT(status["wall_s"].get<double>(),
            status["attempt_wall_s"].get<double>() + first["wall_s"].get<double>() - 1.0)
      << status;
}

// A lost node (slurmd and every process of its task killed, kill -9): Slurm marks it down after
// SlurmdTimeout (10 s on the test's cluster) and requeues the task (--requeue); back in service,
// the task runs again, its runs resume from their checkpoints, and the files are a local
// sweep's. Slurm holds a requeued task for about two minutes: the test lets it go at once.
TEST_F(SlurmSweep, Slurm_a_task_on_a_lost_node_is_requeued_and_its_runs_resume) {
  write("study.toml", "name = 'lost'\n[run]\nT = 300\nsave-every = 100\n[[grid]]\nN = 200\n"
                      "seeds = 2\n");
  ASSERT_EQ(shoal("sweep study.toml --out local --quiet").status, 0);
  const std::string job = submit("study.toml --out slurm");
  ASSERT_FALSE(job.empty()) << read(path("submit.log"));
  const fs::path first = path("slurm/N200_seed1");
  const auto under_way = [&] {
    return read(first / "run.log").find("\nstep ") != std::string::npos;
  };
  ASSERT_TRUE(wait_until(under_way, 60)) << read(first / "run.log") << slurm("squeue");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(cluster("kill-node"), 0) << read(path("cluster.log"));
  ASSERT_TRUE(wait_until([&] { return job_state(job) == "PENDING"; }, 90))
      << job_state(job) << slurm("squeue") << read(cluster_ + "/slurmctld.log");
  ASSERT_EQ(cluster("start-node"), 0) << read(path("cluster.log"));
  // Released only once the node is idle again and has had a few seconds to clean up after the
  // killed task: released at once, the new attempt could start before slurmd's clean-up of the
  // old one and be killed by it (WTERMSIG 15 within 0.1 s of its start).
  ASSERT_TRUE(wait_until([&] { return slurm("sinfo -h -o %T").find("idle") == 0; }, 60))
      << slurm("sinfo") << read(cluster_ + "/slurmctld.log");
  std::this_thread::sleep_for(std::chrono::seconds(5));
  slurm("scontrol update JobId=" + job + " StartTime=now");
  ASSERT_TRUE(wait_gone(job, 120)) << slurm("squeue") << read(cluster_ + "/slurmctld.log");
  // The task's log holds both attempts (--open-mode=append).
  const std::string task_log = read(path("slurm/slurm/task-0.log"));
  std::size_t starts = 0;
  for (std::size_t at = task_log.find("starting N200_seed1"); at != std::string::npos;
       at = task_log.find("starting N200_seed1", at + 1))
    ++starts;
  EXPECT_EQ(starts, 2u) << task_log;
  EXPECT_NE(read(first / "run.log").find("sweep: shoal run --restart run.h5"), std::string::npos)
      << read(first / "run.log");
  EXPECT_EQ(summary_statuses(path("slurm/summary.csv")),
            (std::multiset<std::string>{"N200_seed1=complete", "N200_seed2=complete"}));
  fs::remove_all(path("slurm/slurm"));
  expect_same_files(path("local"), path("slurm"));
}

// slurmd alone killed (kill -9) mid-run and started again within SlurmdTimeout: the task's
// processes live on under their slurmstepd, which the new slurmd finds again; the task ends as
// if nothing had happened, once, with a local sweep's files.
TEST_F(SlurmSweep, Slurm_a_killed_slurmd_started_again_leaves_its_task_running) {
  write("study.toml", "name = 'daemon'\n[run]\nT = 300\nsave-every = 100\n[[grid]]\nN = 200\n"
                      "seeds = 2\n");
  ASSERT_EQ(shoal("sweep study.toml --out local --quiet").status, 0);
  const std::string job = submit("study.toml --out slurm");
  ASSERT_FALSE(job.empty()) << read(path("submit.log"));
  const auto under_way = [&] {
    for (const char* run : {"slurm/N200_seed1/run.log", "slurm/N200_seed2/run.log"})
      if (read(path(run)).find("\nstep ") != std::string::npos) return true;
    return false;
  };
  ASSERT_TRUE(wait_until(under_way, 60)) << slurm("squeue");
  const pid_t slurmd = std::atoi(read(cluster_ + "/slurmd.pid").c_str());
  ASSERT_GT(slurmd, 0);
  ASSERT_EQ(kill(slurmd, SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(cluster("start-node"), 0) << read(path("cluster.log"));
  ASSERT_TRUE(wait_gone(job, 120)) << slurm("squeue") << read(cluster_ + "/slurmctld.log");
  const std::string task_log = read(path("slurm/slurm/task-0.log"));
  EXPECT_EQ(task_log.find("stopping"), std::string::npos) << task_log;
  EXPECT_EQ(summary_statuses(path("slurm/summary.csv")),
            (std::multiset<std::string>{"N200_seed1=complete", "N200_seed2=complete"}));
  fs::remove_all(path("slurm/slurm"));
  expect_same_files(path("local"), path("slurm"));
}

}  // namespace
