// `shoal sweep` end to end: the dry run, a study and its summary, resumption after kills at random
// moments (the same files as an uninterrupted sweep) and after SIGTERM or Ctrl-C, a failing run
// among good ones, folders that hold other runs, MPI (2 ranks) and a real single-node Slurm
// against the local sweep, with its failures: a time limit, a scancel, a lost node, slurmd.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "shoal/run/memory.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Result;
using shoal::test::shoal_executable;

std::string read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

/// summary.csv without its wall_s column (the one thing a clock decides).
std::string csv_without_wall(const fs::path& file) {
  std::string out;
  std::size_t wall = std::string::npos;
  for (const std::string& line : lines(read(file))) {
    std::vector<std::string> cells = split(line);
    if (wall == std::string::npos)
      wall = std::size_t(std::find(cells.begin(), cells.end(), "wall_s") - cells.begin());
    if (wall < cells.size()) cells.erase(cells.begin() + std::ptrdiff_t(wall));
    for (const std::string& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

const char* small_study = R"(name = "small"
[run]
T = 4
save-every = 50
[[grid]]
N = [40, 80]
seeds = 2
[[grid]]
N = 60
Ia = [5, 9]
)";

/// The project's script that starts and stops a single-node Slurm.
std::string slurm_cluster() { return std::string(shoal::test::source_folder()) + "/scripts/cluster/slurm-cluster.sh"; }

class Sweep : public shoal::test::CliFixture {
 protected:
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
  }
  void copy_study(const std::string& name) const {
    fs::copy_file(fs::path(shoal::test::source_folder()) / "studies" / name, path(name), fs::copy_options::overwrite_existing);
  }

  /// Every file of study folder `a` is in `b` with the same content (HDF5 files by h5diff, which
  /// compares every dataset and attribute bit for bit), and `b` holds no other file; run.log
  /// (the runs' own output, with timings) and wall_s are left out.
  void expect_same_files(const fs::path& a, const fs::path& b) const {
    std::set<std::string> in_a, in_b;
    for (const auto& e : fs::recursive_directory_iterator(a))
      if (e.is_regular_file()) in_a.insert(fs::relative(e.path(), a).string());
    for (const auto& e : fs::recursive_directory_iterator(b))
      if (e.is_regular_file()) in_b.insert(fs::relative(e.path(), b).string());
    EXPECT_EQ(in_a, in_b);
    int compared = 0;
    for (const std::string& f : in_a) {
      if (!in_b.count(f)) continue;
      const fs::path name = fs::path(f).filename();
      if (name == "run.log") continue;
      ++compared;
      if (name == "run.analysis.h5") {
        // Its root attributes are its summary's (run.summary.json, compared as text too) and
        // source_absolute, the run's absolute path, which differs between the two folders.
        const std::string cmd = "h5diff -q --exclude-attribute / '" + (a / f).string() + "' '" +
                                (b / f).string() + "' > /dev/null 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << f;
      } else if (name.extension() == ".h5") {
        EXPECT_TRUE(identical((a / f).string(), (b / f).string())) << f;
      } else if (name == "summary.csv") {
        EXPECT_EQ(csv_without_wall(a / f), csv_without_wall(b / f)) << f;
      } else if (name == "status.json" || name == "summary.json") {
        auto without_wall = [](nlohmann::json j) {
          if (j.contains("wall_s")) j.erase("wall_s");
          for (const char* key : {"attempt_wall_s", "attempt_run_cpu_s", "attempt_analyze_cpu_s"})
            if (j.contains(key)) j.erase(key);
          if (j.contains("runs"))
            for (auto& r : j["runs"]) r.erase("wall_s");
          return j;
        };
        EXPECT_EQ(without_wall(nlohmann::json::parse(read(a / f))),
                  without_wall(nlohmann::json::parse(read(b / f))))
            << f;
      } else {
        EXPECT_EQ(read(a / f), read(b / f)) << f;
      }
    }
    EXPECT_GT(compared, 0);
  }

  /// The summary.csv rows as maps column -> cell.
  std::vector<std::map<std::string, std::string>> summary_rows(const fs::path& csv) const {
    const std::vector<std::string> all = lines(read(csv));
    std::vector<std::map<std::string, std::string>> rows;
    if (all.empty()) return rows;
    const std::vector<std::string> header = split(all[0]);
    for (std::size_t i = 1; i < all.size(); ++i) {
      const std::vector<std::string> cells = split(all[i]);
      std::map<std::string, std::string> row;
      for (std::size_t c = 0; c < header.size() && c < cells.size(); ++c) row[header[c]] = cells[c];
      rows.push_back(row);
    }
    return rows;
  }

  /// The run's trajectory's checkpoint step (the newer of its two slots), by h5dump; -1 if none.
  long long checkpoint_step(const fs::path& trajectory) const {
    long long newest = -1;
    for (const char* slot : {"slot0", "slot1"}) {
      const std::string cmd = "h5dump -a /checkpoint/" + std::string(slot) + "/step '" +
                              trajectory.string() + "' > '" + path("step.txt") + "' 2>/dev/null";
      if (std::system(cmd.c_str()) != 0) continue;
      const std::string dump = read(path("step.txt"));
      const std::size_t at = dump.find("(0): ");
      if (at != std::string::npos) newest = std::max(newest, std::atoll(dump.c_str() + at + 5));
    }
    return newest;
  }
  /// Starts `shoal args` in the test's folder without waiting; its output goes to `log`.
  pid_t start(const std::string& args, const std::string& log) const {
    const pid_t pid = fork();
    if (pid == 0) {
      if (chdir(dir_.c_str()) != 0) _exit(127);
      const std::string command = "exec " + std::string(shoal_executable()) + " " + args +
                                  " >> '" + path(log) + "' 2>&1";
      execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
      _exit(127);
    }
    return pid;
  }
};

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

TEST_F(Sweep, dry_run_lists_each_runs_memory_and_the_slurm_script_asks_for_the_largest) {
  write("mem.toml", "name = \"mem\"\n[run]\nT = 1\n[[grid]]\nN = [1000, 200000]\n");
  const Result r = shoal("sweep mem.toml --dry-run");
  ASSERT_EQ(r.status, 0) << r.output;
  const double small = shoal::estimated_run_bytes(1000, false, 1e-10);  // auto: direct
  const double large = shoal::estimated_run_bytes(200000, true, 1e-10);  // auto: the FMM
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
