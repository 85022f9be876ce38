// `shoal sweep` end to end: the dry run, a study and its summary, resumption after kills at random
// moments (the same files as an uninterrupted sweep) and after SIGTERM or Ctrl-C, a failing run
// among good ones, folders that hold other runs, MPI (2 ranks) against the local sweep.
// The same against a real single-node Slurm: test_study_slurm.cpp.
#include <random>

#include "shoal/core/parameters.hpp"
#include "shoal/core/text.hpp"
#include "shoal/io/trajectory.hpp"
#include "shoal/run/memory.hpp"
#include "sweep_fixture.hpp"

namespace {

namespace fs = std::filesystem;
using namespace shoal::test;

TEST_F(Sweep, dry_run_lists_every_run_and_its_cost_and_writes_nothing) {
  copy_study("quick.toml");
  const Result r = shoal("sweep quick.toml --dry-run");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<std::string> out = lines(r.output);
  ASSERT_EQ(out.size(), 14u) << r.output;
  EXPECT_EQ(out.back().rfind("13 runs, ", 0), 0u) << out.back();
  EXPECT_NE(out.back().find("about"), std::string::npos);
  EXPECT_NE(out[0].find("quick/N"), std::string::npos) << out[0];
  EXPECT_FALSE(fs::exists(path("quick")));
  // --only narrows it.
  const Result only = shoal("sweep quick.toml --dry-run --only N=100");
  ASSERT_EQ(only.status, 0) << only.output;
  EXPECT_EQ(lines(only.output).back().rfind("9 runs, ", 0), 0u) << only.output;
}

TEST_F(Sweep, bad_input_exits_2_names_the_problem_and_writes_nothing) {
  write("bad.toml", "name = 'bad'\n[[grid]]\nN = [100, 0]\n");
  Result r = shoal("sweep bad.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("grid 1 (N = 0): key 'N' in this run must be from 1"), std::string::npos) << r.output;
  write("bad2.toml", "name = 'bad'\n[[grid]]\nN = 10\nvelocity = 3\n");
  r = shoal("sweep bad2.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("bad2.toml:4: grid 1: unknown key 'velocity'"), std::string::npos)
      << r.output;
  r = shoal("sweep missing.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  write("ok.toml", small_study);
  r = shoal("sweep ok.toml --only N=1234");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("matches none"), std::string::npos) << r.output;
  r = shoal("sweep ok.toml --submit");
  EXPECT_EQ(r.status, 2) << r.output;
  for (const char* f : {"bad", "bad2", "ok"}) EXPECT_FALSE(fs::exists(path(f))) << f;
}

TEST_F(Sweep, quick_end_to_end_then_again_skips_everything) {
  copy_study("quick.toml");
  const Result r = shoal("sweep quick.toml --jobs 2");
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path out = path("quick");
  const auto rows = summary_rows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 13u);
  std::set<std::string> folders;
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("status"), "complete") << row.at("run");
    folders.insert(row.at("run"));
    for (const char* f : {"config.toml", "run.h5", "run.analysis.h5", "run.summary.json"})
      EXPECT_TRUE(fs::exists(out / row.at("run") / f)) << row.at("run") << "/" << f;
    EXPECT_EQ(row.at("steps"), "3000");
    EXPECT_EQ(row.at("T"), "30.0");
    const double P = std::stod(row.at("polarization_mean_last80"));
    EXPECT_GT(P, 0.0);
    EXPECT_LT(P, 1.0);
    EXPECT_GT(std::stod(row.at("wall_s")), 0.0);
    // The row's P is the run's own summary's.
    const auto summary = nlohmann::json::parse(read(out / row.at("run") / "run.summary.json"));
    EXPECT_EQ(std::stod(row.at("polarization_mean_last80")),
              summary["polarization_mean_last80"].get<double>());
  }
  EXPECT_TRUE(folders.count("N50_seed1") && folders.count("N100_Ia5_seed1") &&
              folders.count("N100_In0.3_seed1") && folders.count("N100_If0_seed1"));
  const auto row = std::find_if(rows.begin(), rows.end(),
                                [](const auto& r) { return r.at("run") == "N100_In0.7_seed1"; });
  ASSERT_NE(row, rows.end());
  EXPECT_EQ(row->at("In"), "0.7");
  EXPECT_EQ(row->at("N"), "100");
  EXPECT_EQ(row->at("seed"), "1");
  // summary.json holds the same rows, and the fits.
  const auto document = nlohmann::json::parse(read(out / "summary.json"));
  EXPECT_EQ(document["runs"].size(), 13u);
  EXPECT_EQ(document["study"], "quick");
  EXPECT_EQ(document["fits"]["order_vs_Ia_over_In"]["points"].get<int>(), 10);  // at I_f = 0.01
  const std::string table = read(out / "table.md");
  EXPECT_NE(table.find("| 1 N | 9 | 0.5 | 0.01 | 50, 100, 200 | 30 | 2 | 6 | 6 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("1/(1 − P)"), std::string::npos);

  // A run's config.toml is exactly what it ran with: run from it again, the same file.
  const fs::path one = out / "N100_In0.7_seed1";
  const std::string again_cmd = "cd '" + one.string() + "' && OMP_PROC_BIND=false " +
                                shoal_executable() + " run --config config.toml --out again.h5 --quiet";
  ASSERT_EQ(std::system(again_cmd.c_str()), 0);
  EXPECT_TRUE(identical((one / "run.h5").string(), (one / "again.h5").string()));
  fs::remove(one / "again.h5");

  // Again: nothing to do, nothing rewritten but the summary.
  const auto stamp = fs::last_write_time(out / "N50_seed1" / "run.h5");
  const Result again = shoal("sweep quick.toml");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_EQ(fs::last_write_time(out / "N50_seed1" / "run.h5"), stamp);
  EXPECT_NE(again.output.find("13 of 13 runs complete already"), std::string::npos) << again.output;
}

TEST_F(Sweep, a_runs_log_holds_what_the_run_and_the_analysis_printed) {
  // The sweep's --quiet is its own: the runs still print into their run.log.
  write("study.toml", "name = 'logged'\n[run]\nT = 2\n[[grid]]\nN = 30\n");
  const Result r = shoal("sweep study.toml --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string log = read(path("study/N30_seed1/run.log"));
  // Each stage's command, then its own lines: the run's last, the analysis's last.
  const std::size_t run_at = log.find("sweep: shoal run --config config.toml --out run.h5");
  const std::size_t ran = log.find("shoal: 200 steps of 30 swimmers");
  const std::size_t analyze_at =
      log.find("sweep: shoal analyze run.h5 --config config.toml --overwrite");
  const std::size_t analysed = log.find("analyze: 3 frames of 30 fish; wrote 'run.analysis.h5'");
  EXPECT_NE(run_at, std::string::npos) << log;
  EXPECT_NE(ran, std::string::npos) << log;
  EXPECT_NE(analyze_at, std::string::npos) << log;
  EXPECT_NE(analysed, std::string::npos) << log;
  EXPECT_TRUE(run_at < ran && ran < analyze_at && analyze_at < analysed) << log;
}

TEST_F(Sweep, killed_at_random_moments_and_resumed_ends_with_the_same_files) {
  write("study.toml", small_study);
  const auto began = std::chrono::steady_clock::now();
  ASSERT_EQ(shoal("sweep study.toml --out reference --quiet --jobs 2").status, 0);
  // The moments: 3 % to 15 % of an uninterrupted sweep's time after each start, so that eight
  // kills fall within the sweep however fast this machine is, and their sum leaves it unfinished.
  const double whole_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - began).count();
  // Kill the sweep (kill -9: its runs die with it, through their parent-death signal) or one of
  // its runs (kill -9: the sweep records it as failed and goes on) at random moments, and start
  // it again, until it completes.
  std::mt19937 random(20261216);
  std::uniform_real_distribution<double> fraction(0.03, 0.15);
  int kills = 0, run_kills = 0, status = -1;
  for (int attempt = 0; attempt < 40 && status != 0; ++attempt) {
    const pid_t sweep = start("sweep study.toml --out resumed --jobs 2", "resumed.log");
    int raw = 0;
    bool ended = false;
    if (kills < 8) {
      std::this_thread::sleep_for(
          std::chrono::milliseconds(std::max(20L, long(fraction(random) * whole_ms))));
      if (waitpid(sweep, &raw, WNOHANG) == 0) {
        ++kills;
        // The runs are children of the sweep's worker threads: look in every thread's list.
        const auto runs_of_sweep = [sweep] {
          std::vector<pid_t> runs;
          for (const auto& task :
               fs::directory_iterator("/proc/" + std::to_string(sweep) + "/task")) {
            std::ifstream children(task.path() / "children");
            for (pid_t child; children >> child;) runs.push_back(child);
          }
          return runs;
        };
        const bool kill_a_run = random() % 3 == 0;
        std::vector<pid_t> runs = runs_of_sweep();
        // A moment between two of the sweep's runs (seen on a loaded machine) would leave the
        // run's kill untried: wait up to 0.5 s for the next run to start.
        for (int wait = 0; kill_a_run && runs.empty() && wait < 50 && !ended; ++wait) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
          ended = waitpid(sweep, &raw, WNOHANG) != 0;
          if (!ended) runs = runs_of_sweep();
        }
        if (ended) {
          --kills;  // it finished first: nothing was killed
        } else if (kill_a_run && !runs.empty()) {
          kill(runs[random() % runs.size()], SIGKILL);
          ++run_kills;
        } else {
          kill(sweep, SIGKILL);
        }
      }
    }
    if (!ended) waitpid(sweep, &raw, 0);
    status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  ASSERT_EQ(status, 0) << read(path("resumed.log"));
  EXPECT_EQ(kills, 8) << "an uninterrupted sweep took " << whole_ms << " ms";
  EXPECT_GE(run_kills, 1);
  expect_same_files(path("reference"), path("resumed"));
}

/// "ETA m:ss" at the end of a progress line, in seconds; -1 if none.
int eta_of(const std::string& line) {
  const std::size_t at = line.rfind("ETA ");
  int m = 0, s = 0;
  if (at == std::string::npos || std::sscanf(line.c_str() + at, "ETA %d:%d", &m, &s) != 2)
    return -1;
  return 60 * m + s;
}

TEST_F(Sweep, a_resumed_run_counts_what_is_left_in_the_eta_and_every_attempt_in_wall_s) {
  // 40000 steps of 200 fish, estimated at about 7 s here; the sweep is killed (kill -9, its run
  // with it) once the run's file holds half its 401 frames, then run again.
  write("study.toml", "name = 'resumed'\n[run]\nT = 400\nsave-every = 100\n[[grid]]\nN = 400\n");
  const fs::path folder = path("study/N400_seed1");
  const auto began = std::chrono::steady_clock::now();
  const pid_t sweep = start("sweep study.toml", "first.log");
  const std::string frames_cmd = "HDF5_USE_FILE_LOCKING=FALSE h5ls '" +
                                 (folder / "run.h5").string() + "/frames/step' > '" +
                                 path("frames.txt") + "' 2>/dev/null";
  int frames = 0, raw = 0;
  bool ended = false;
  while (frames < 201 && !ended) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ended = waitpid(sweep, &raw, WNOHANG) == sweep;
    if (std::system(frames_cmd.c_str()) == 0) {
      const std::string listing = read(path("frames.txt"));
      const std::size_t brace = listing.find('{');
      if (brace != std::string::npos) frames = std::atoi(listing.c_str() + brace + 1);
    }
  }
  ASSERT_FALSE(ended) << "the sweep ended before half its run: " << read(path("first.log"));
  kill(sweep, SIGKILL);
  const double killed_after =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  waitpid(sweep, &raw, 0);
  // The dry run shows the run's estimate and what is left of it.
  const Result dry = shoal("sweep study.toml --dry-run");
  ASSERT_EQ(dry.status, 0) << dry.output;
  int dry_full_m = -1, dry_full_s = -1, dry_left_m = -1, dry_left_s = -1;
  EXPECT_EQ(std::sscanf(dry.output.c_str(), "study/N400_seed1  ~%d:%d (%d:%d left)", &dry_full_m,
                        &dry_full_s, &dry_left_m, &dry_left_s),
            4)
      << dry.output;
  const Result again = shoal("sweep study.toml");
  ASSERT_EQ(again.status, 0) << again.output;

  // The restart went on from step S: the resumed ETA is the estimate of the steps left (and the
  // whole analysis), not of the whole run. Tolerance: the two ETAs' rounding to whole seconds
  // and the analysis's share, which the proportion below does not take out (about 0.3 s).
  const std::string log = read(folder / "run.log");
  const std::size_t restart = log.find("sweep: shoal run --restart run.h5");
  ASSERT_NE(restart, std::string::npos) << log;
  long long S = -1, total = -1;
  const std::size_t step = log.find("\nstep ", restart);
  ASSERT_NE(step, std::string::npos) << log;
  ASSERT_EQ(std::sscanf(log.c_str() + step, "\nstep %lld/%lld", &S, &total), 2) << log;
  ASSERT_EQ(total, 40000);
  EXPECT_GE(S, 20000 - 1);
  const int full = eta_of(lines(read(path("first.log"))).at(0));
  const int left = eta_of(lines(again.output).at(0));
  ASSERT_GT(full, 4) << read(path("first.log"));
  const double expected = full * double(total - S) / double(total);
  EXPECT_NEAR(left, expected, 1.5) << again.output << "\nfrom step " << S << " of " << total;
  EXPECT_EQ(60 * dry_full_m + dry_full_s, full) << dry.output;
  EXPECT_EQ(60 * dry_left_m + dry_left_s, left) << dry.output;

  // wall_s: both attempts; the killed one until its run last wrote (within 0.75 s of the kill:
  // the sweep's start and the last frame before the kill, on a loaded machine).
  const auto status = nlohmann::json::parse(read(folder / "status.json"));
  ASSERT_EQ(status["status"], "complete") << status;
  const double wall = status["wall_s"].get<double>();
  const double attempt = status["attempt_wall_s"].get<double>();
  EXPECT_GT(attempt, 0.0);
  EXPECT_NEAR(wall - attempt, killed_after, 0.75) << status;
  // The attempt's CPU seconds, run and analysis: some, and no more than its wall time on every core.
  const double cpu = status["attempt_run_cpu_s"].get<double>() +
                     status["attempt_analyze_cpu_s"].get<double>();
  EXPECT_GT(status["attempt_run_cpu_s"].get<double>(), 0.0) << status;
  EXPECT_GT(status["attempt_analyze_cpu_s"].get<double>(), 0.0) << status;
  EXPECT_LE(cpu, attempt * std::thread::hardware_concurrency() + 0.05) << status;
  EXPECT_NE(again.output.find("s in all, with its earlier attempts)"), std::string::npos)
      << again.output;
  const auto rows = summary_rows(path("study/summary.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(std::stod(rows[0].at("wall_s")), wall, 1e-9);
}

TEST_F(Sweep, a_run_killed_by_a_signal_is_recorded_as_such) {
  // Its last line in run.log is a progress line, which says nothing of why it stopped.
  write("study.toml", "name = 'killed'\n[run]\nT = 400\n[[grid]]\nN = 200\n");
  const pid_t sweep = start("sweep study.toml", "sweep.log");
  const fs::path log = path("study/N200_seed1/run.log");
  std::vector<pid_t> runs;
  for (int i = 0; i < 400 && runs.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (read(log).find("\nstep ") == std::string::npos) continue;
    for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(sweep) + "/task")) {
      std::ifstream children(task.path() / "children");
      for (pid_t child; children >> child;) runs.push_back(child);
    }
  }
  ASSERT_EQ(runs.size(), 1u) << read(log);
  kill(runs[0], SIGKILL);
  int raw = 0;
  waitpid(sweep, &raw, 0);
  EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 1) << read(path("sweep.log"));
  const auto status = nlohmann::json::parse(read(path("study/N200_seed1/status.json")));
  EXPECT_EQ(status["status"], "failed");
  EXPECT_EQ(status["stage"], "run");
  EXPECT_EQ(status["exit_status"], 128 + SIGKILL);
  EXPECT_EQ(status["message"], "killed by signal 9 (Killed)") << status;
}

TEST_F(Sweep, a_sweep_stopped_by_SIGTERM_or_Ctrl_C_has_its_runs_checkpoint_where_they_are) {
  // One run of about 8 s whose frames (and so its checkpoints) are at steps 0 and 40000 alone:
  // any other checkpoint is the one the stop asked for. Stopped twice (SIGTERM as Slurm's time
  // limit and scancel send it, SIGINT as a terminal's Ctrl-C, which reaches the sweep alone),
  // each time where it was, then finished: the same files as a sweep never stopped.
  write("study.toml", "name = 'stopped'\n[run]\nT = 400\nsave-every = 100000\n[[grid]]\nN = 200\n");
  ASSERT_EQ(shoal("sweep study.toml --out reference --quiet").status, 0);
  const fs::path run = path("stopped/N200_seed1");
  long long before = 0;
  std::size_t log_from = 0;
  for (const int signal : {SIGTERM, SIGINT}) {
    const pid_t sweep = start("sweep study.toml --out stopped", "stopped.log");
    // Under way: a progress line past this attempt's start.
    const auto under_way = [&] {
      const std::string log = read(run / "run.log");
      return log.size() > log_from && log.find("\nstep ", log_from) != std::string::npos;
    };
    for (int i = 0; i < 400 && !under_way(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    ASSERT_TRUE(under_way()) << read(run / "run.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    kill(sweep, signal);
    int raw = 0;
    waitpid(sweep, &raw, 0);
    EXPECT_EQ(WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, 130) << read(path("stopped.log"));
    const std::string log = read(run / "run.log");
    const std::size_t said = log.find("shoal: interrupted (SIGTERM) at step ", log_from);
    ASSERT_NE(said, std::string::npos) << "signal " << signal << ":\n" << log;
    EXPECT_NE(log.find("checkpoint written", said), std::string::npos) << log;
    const long long step = std::atoll(log.c_str() + said + 37);
    EXPECT_GT(step, before) << log;
    EXPECT_LT(step, 40000) << log;
    EXPECT_EQ(checkpoint_step(run / "run.h5"), step);
    EXPECT_EQ(nlohmann::json::parse(read(run / "status.json"))["status"], "interrupted");
    before = step;
    log_from = log.size();
  }
  const Result finished = shoal("sweep study.toml --out stopped --quiet");
  ASSERT_EQ(finished.status, 0) << finished.output;
  expect_same_files(path("reference"), path("stopped"));
}

TEST_F(Sweep, a_failing_run_is_recorded_and_the_others_finish) {
  // I_f = 1.7e308 overflows the flow: that run stops non-finite (status 1) at its first step.
  write("study.toml", "name = 'failing'\n[run]\nT = 2\n[[grid]]\nN = 30\nIf = [0.01, 1.7e308, 0.02]\n");
  const Result r = shoal("sweep study.toml --jobs 1 --threads-per-run 1");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("1 run failed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("N30_If1.7e+308_seed1 (run, exit status 1"), std::string::npos) << r.output;
  const fs::path out = path("study");
  const auto rows = summary_rows(out / "summary.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("status"), "complete");
  EXPECT_EQ(rows[1].at("status"), "failed");
  EXPECT_EQ(rows[2].at("status"), "complete");
  const auto status = nlohmann::json::parse(read(out / "N30_If1.7e+308_seed1" / "status.json"));
  EXPECT_EQ(status["status"], "failed");
  EXPECT_EQ(status["exit_status"], 1);
  EXPECT_NE(status["message"].get<std::string>().find("non-finite"), std::string::npos) << status;
  // Again: the failed run is tried again (and fails again), the others are not redone.
  const Result again = shoal("sweep study.toml");
  EXPECT_EQ(again.status, 1);
  EXPECT_NE(again.output.find("2 of 3 runs complete already"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("N30_If1.7e+308_seed1 FAILED"), std::string::npos) << again.output;
}

/// The config.toml of a run folder with the lines of the given keys taken out, as a shoal from
/// before those keys wrote it.
void forget_keys(const std::string& file, const std::vector<std::string>& keys) {
  std::ifstream in(file);
  std::string text, line;
  while (std::getline(in, line)) {
    bool drop = false;
    for (const std::string& k : keys) drop = drop || line.rfind(k + " =", 0) == 0;
    if (!drop) text += line + "\n";
  }
  std::ofstream(file) << text;
}

TEST_F(Sweep, a_folder_made_before_an_option_existed_is_resumed_as_it_was_made) {
  // A run folder from before --flow-switch-distance, --initial-headings, --force-memory and
  // --single-cluster-margin: its runs had 0, random, no forcing and the libraries' rule (1).
  write("study.toml", "name = 'old'\n[run]\nT = 1\n[[grid]]\nN = 30\n");
  ASSERT_EQ(shoal("sweep study.toml --quiet").status, 0);
  const std::string config = path("study/N30_seed1/config.toml");
  ASSERT_NE(read(config).find("single-cluster-margin ="), std::string::npos) << read(config);
  forget_keys(config,
              {"flow-switch-distance", "initial-headings", "force-memory", "single-cluster-margin"});
  // Today's default margin (2) is not what that folder's analysis had: refused, saying how to
  // keep it.
  Result r = shoal("sweep study.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("was made before [analyze] single-cluster-margin existed, as with "
                          "single-cluster-margin = 1; the study says 2"),
            std::string::npos)
      << r.output;
  // The study that says what the folder was made with resumes it (nothing to redo).
  write("study.toml",
        "name = 'old'\n[run]\nT = 1\n[analyze]\nsingle-cluster-margin = 1\n[[grid]]\nN = 30\n");
  r = shoal("sweep study.toml");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("1 of 1 runs complete already"), std::string::npos) << r.output;
}

/// The config.toml of a run folder with one key's line set to `line`, as an older shoal wrote it.
void set_key(const std::string& file, const std::string& key, const std::string& line) {
  std::ifstream in(file);
  std::string text, l;
  while (std::getline(in, l)) text += (l.rfind(key + " =", 0) == 0 ? line : l) + "\n";
  std::ofstream(file) << text;
}

TEST_F(Sweep, a_folder_made_when_a_default_differed_keeps_it_in_all_its_runs) {
  // One run of two made when --flow-tol's default was 1e-10: the second run, new, takes 1e-10
  // too (a study sums its flow one way throughout), and both trajectories record it.
  write("study.toml", "name = 'old'\n[run]\nT = 0.5\nflow = 'fmm'\n[[grid]]\nN = [30, 40]\n");
  ASSERT_EQ(shoal("sweep study.toml --only N=30 --quiet").status, 0);
  const std::string first = path("study/N30_seed1/config.toml");
  set_key(first, "flow-tol", "flow-tol = 1e-10");
  fs::remove(path("study/N30_seed1/run.h5"));  // made again, as the older shoal would have
  Result r = shoal("sweep study.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("was made when [run] flow-tol's default was 1e-10: all its runs keep "
                          "1e-10"),
            std::string::npos)
      << r.output;
  for (const char* run : {"N30_seed1", "N40_seed1"}) {
    EXPECT_NE(read(path(std::string("study/") + run + "/config.toml")).find("flow-tol = 1e-10"),
              std::string::npos)
        << run;
    EXPECT_EQ(shoal::read_run_info(path(std::string("study/") + run + "/run.h5")).flow_tol, 1e-10)
        << run;
  }
  // A study that names its tolerance is held to it: the folder holds other runs.
  write("study.toml", "name = 'old'\n[run]\nT = 0.5\nflow = 'fmm'\nflow-tol = " +
                          shoal::exact(shoal::default_flow_tolerance) +
                          "\n[[grid]]\nN = [30, 40]\n");
  r = shoal("sweep study.toml");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("holds another run: its config.toml has [run] flow-tol = 1e-10"),
            std::string::npos)
      << r.output;
}

TEST_F(Sweep, a_folder_holding_other_runs_is_refused_and_left_alone) {
  write("study.toml", small_study);
  ASSERT_EQ(shoal("sweep study.toml --only N=40 --quiet").status, 0);
  const std::string before = read(path("study/summary.csv"));
  // Another study into the same folder.
  write("other.toml", "name = 'other'\n[[grid]]\nN = 40\n");
  Result r = shoal("sweep other.toml --out study");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("holds the runs of study 'small', not of 'other'"), std::string::npos)
      << r.output;
  // The same study with another T: its runs' folders hold runs of other parameters.
  std::string changed = small_study;
  changed.replace(changed.find("T = 4"), 5, "T = 5");
  write("study.toml", changed);
  r = shoal("sweep study.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("holds another run: its config.toml has [run] T = 4, the study says 5"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(read(path("study/summary.csv")), before);
  EXPECT_FALSE(fs::exists(path("study/N80_seed1")));
  // A folder that is no study's.
  fs::create_directories(path("notes"));
  write("notes/readme.txt", "mine");
  r = shoal("sweep other.toml --out notes");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("is not a study's folder"), std::string::npos) << r.output;
  // A sweep killed as it began, while it wrote its marker: a folder holding only the marker's
  // temporary file is its own, resumed (this was refused as no study's folder).
  fs::create_directories(path("begun"));
  write("begun/sweep.json.tmp-12345", "{\"format\": \"shoal-");
  r = shoal("sweep other.toml --out begun --quiet");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("begun/sweep.json")));
  EXPECT_FALSE(fs::exists(path("begun/sweep.json.tmp-12345")));
}

TEST_F(Sweep, the_table_has_a_column_for_each_option_a_grid_sets_beyond_table_s1s) {
  write("study.toml", "name = 'switch'\n[run]\nT = 0.5\nN = 20\n"
                      "[[grid]]\nflow-switch-distance = [0, 0.05]\n"
                      "[[grid]]\ninitial-headings = 'aligned'\n");
  const Result r = shoal("sweep study.toml --only grid=2 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string table = read(path("study/table.md"));
  EXPECT_NE(table.find("| grid | I_a | I_n | I_f | N | T | flow-switch-distance | "
                       "initial-headings | #MC |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 1 | 9 | 0.5 | 0.01 | 20 | 0.5 | 0, 0.05 | random | 1 | 2 | 0 |"),
            std::string::npos) << table;
  EXPECT_NE(table.find("| 2 | 9 | 0.5 | 0.01 | 20 | 0.5 | 0 | aligned | 1 | 1 | 1 |"),
            std::string::npos) << table;
}

TEST_F(Sweep, the_summary_names_its_files_and_a_range_its_step) {
  write("study.toml", "name = 'ranged'\n[run]\nT = 0.5\n[[grid]]\nN = \"20:40:10\"\n");
  const Result r = shoal("sweep study.toml --only N=20");
  ASSERT_EQ(r.status, 0) << r.output;
  // Where the summary is, on the sweep's last line.
  const std::vector<std::string> out = lines(r.output);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.back(),
            "sweep: summary in study/summary.csv, study/summary.json and study/table.md")
      << r.output;
  const std::string table = read(path("study/table.md"));
  EXPECT_NE(table.find("| 1 | 9 | 0.5 | 0.01 | 20–40, step 10 | 0.5 | 1 | 3 | 1 |"),
            std::string::npos)
      << table;
  // Table S1's columns only, where no grid varies another option.
  EXPECT_NE(table.find("| grid | I_a | I_n | I_f | N | T | #MC |"), std::string::npos) << table;
  const Result again = shoal("sweep study.toml --summary-only");
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("sweep: summary in study/summary.csv"), std::string::npos)
      << again.output;
  // --quiet: nothing but errors.
  const Result quiet = shoal("sweep study.toml --summary-only --quiet");
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.output, "");
}

TEST_F(Sweep, summary_only_reports_what_is_complete) {
  write("study.toml", small_study);
  ASSERT_EQ(shoal("sweep study.toml --only N=80,seed=2 --quiet").status, 0);
  ASSERT_EQ(shoal("sweep study.toml --summary-only").status, 0);
  const auto rows = summary_rows(path("study/summary.csv"));
  ASSERT_EQ(rows.size(), 6u);
  int complete = 0, pending = 0;
  for (const auto& row : rows) {
    complete += row.at("status") == "complete";
    pending += row.at("status") == "pending";
  }
  EXPECT_EQ(complete, 1);
  EXPECT_EQ(pending, 5);
}

TEST_F(Sweep, mpi_two_ranks_give_the_same_files_as_a_local_sweep) {
  const Result version = shoal("--version");
  if (version.output.find(", MPI") == std::string::npos || std::system("command -v mpirun >/dev/null") != 0)
    GTEST_SKIP() << "this shoal was built without MPI, or there is no mpirun";
  write("study.toml", small_study);
  ASSERT_EQ(shoal("sweep study.toml --out local --quiet").status, 0);
  // timeout: a rank that never starts or never ends fails the test instead of hanging CI.
  const std::string cmd = "cd '" + dir_.string() + "' && timeout -k 10 120 mpirun " +
                          "--allow-run-as-root --oversubscribe -n 2 " + shoal_executable() +
                          " sweep study.toml --out mpi > mpi.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read(path("mpi.log"));
  const std::string log = read(path("mpi.log"));
  EXPECT_NE(log.find("on rank 0"), std::string::npos) << log;
  EXPECT_NE(log.find("on rank 1"), std::string::npos) << log;
  expect_same_files(path("local"), path("mpi"));
}


TEST_F(Sweep, dry_run_lists_each_runs_memory_and_the_slurm_script_asks_for_the_largest) {
  write("mem.toml", "name = \"mem\"\n[run]\nT = 1\n[[grid]]\nN = [1000, 200000]\n");
  const Result r = shoal("sweep mem.toml --dry-run");
  ASSERT_EQ(r.status, 0) << r.output;
  const double small = shoal::estimated_run_bytes(1000, false, shoal::default_flow_tolerance);
  const double large = shoal::estimated_run_bytes(200000, true, shoal::default_flow_tolerance);
  const std::vector<std::string> out = lines(r.output);
  ASSERT_EQ(out.size(), 3u) << r.output;
  ASSERT_EQ(out[1].rfind("mem/N200000_seed1  ~", 0), 0u) << out[1];
  for (const auto& [line, bytes] : {std::pair{out[0], small}, std::pair{out[1], large}})
    EXPECT_NE(line.find("  ~" + shoal::gigabytes(bytes) + " "), std::string::npos) << line;
  EXPECT_NE(out[2].find("at most about " + shoal::gigabytes(large) + " of memory a run"),
            std::string::npos)
      << out[2];

  ASSERT_EQ(shoal("sweep mem.toml --slurm --quiet").status, 0);
  const std::string script = read(path("mem/slurm/sweep.sbatch"));
  const std::size_t at = script.find("#SBATCH --mem=");
  ASSERT_NE(at, std::string::npos) << script;
  const long mem = std::stol(script.substr(at + 14));
  EXPECT_EQ(script.substr(at + 14 + std::to_string(mem).size(), 2), "M\n");
  EXPECT_EQ(mem, 256 + long(1.5 * large / (1 << 20))) << script.substr(at, 40);
}

}  // namespace
