// `shoal run --restart` and the run's survival: a restart equals a run never interrupted, a
// killed run leaves a readable file, Ctrl-C and SIGTERM checkpoint, a second writer is refused.
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "cli_run_fixture.hpp"

#include "shoal/core/parameters.hpp"
#include "shoal/io/trajectory.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Cli;
using shoal::test::Result;
using shoal::test::ring;
using shoal::test::ring_y;
using shoal::test::shoal_executable;
using shoal::test::write_minimal_init;

/// Starts `shoal run` with args, sends signal after delay_ms, and returns its exit status.
int run_and_signal(const std::vector<std::string>& args, int signal, int delay_ms) {
  const pid_t child = fork();
  if (child == 0) {
    setenv("OMP_PROC_BIND", "false", 1);
    std::vector<char*> argv{const_cast<char*>(shoal_executable()), const_cast<char*>("run")};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(shoal_executable(), argv.data());
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  kill(child, signal);
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

TEST_F(Cli, restart_of_a_file_that_is_no_run_points_to_init) {
  // An imported trajectory has frames but no run to continue: the restart said "no attribute
  // 'I_a'"; it points to --init, and leaves the file as it was.
  std::ofstream(path("tracks.csv")) << "frame,id,x,y\n0,a,0,0\n0,b,1,0\n0,c,0,1\n"
                                       "1,a,0.1,0\n1,b,1.1,0\n1,c,0.1,1\n";
  ASSERT_EQ(shoal("import tracks.csv --out tracks.h5").status, 0);
  const auto before = fs::file_size(path("tracks.h5"));
  Result r = shoal("run --restart tracks.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: 'tracks.h5' is an imported trajectory, not a run: start from "
                      "its last frame with --init tracks.h5\n");
  EXPECT_EQ(fs::file_size(path("tracks.h5")), before);
  // A file of frames alone (another program's): the same pointer.
  write_minimal_init(path("frames.h5"), {0.0, 2.0}, {0.0, 0.0}, {0.0, 1.0});
  r = shoal("run --restart frames.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: 'frames.h5' is not a run (it lacks the attributes of one: "
                      "I_a, dt, T, ...): start from its last frame with --init frames.h5\n");
  // And the pointer holds: --init starts a run from its last frame.
  r = shoal("run --init tracks.h5 --T 0.02 --out from-tracks.h5 --quiet");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("from-tracks.h5")).N, 3);
}

TEST_F(Cli, restart_sums_the_flow_as_its_run_did) {
  // At 600 fish `--flow auto` is the direct sum; a run started with the FMM must go on with it,
  // at its tolerance (not the default).
  const std::string args = " --N 600 --save-every 10 --seed 3 --quiet";
  ASSERT_EQ(shoal("run --T 1 --flow fmm --flow-tol 1e-8 --out straight.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 0.5 --flow fmm --flow-tol 1e-8 --out resumed.h5" + args).status, 0);
  const shoal::RunInfo info = shoal::read_run_info(path("resumed.h5"));
  EXPECT_EQ(info.flow, "fmm");
  EXPECT_EQ(info.flow_tol, 1e-8);
  ASSERT_NE(info.flow_tol, shoal::default_flow_tolerance);
  EXPECT_EQ(info.delaunay, "repair");

  // A different method or tolerance is refused and leaves the file alone.
  Result r = shoal("run --restart resumed.h5 --T 1 --flow direct --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--flow direct disagrees"), std::string::npos) << r.output;
  r = shoal("run --restart resumed.h5 --T 1 --flow-tol 1e-10 --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--flow-tol"), std::string::npos) << r.output;

  r = shoal("run --restart resumed.h5 --T 1 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(identical(path("straight.h5"), path("resumed.h5")));
  ASSERT_EQ(shoal("run --T 1 --out direct.h5" + args).status, 0);
  EXPECT_FALSE(identical(path("straight.h5"), path("direct.h5"), "/frames/x"));
}

TEST_F(Cli, restart_equals_a_run_never_interrupted) {
  const std::string args = " --N 120 --save-every 20 --seed 2 --quiet";
  ASSERT_EQ(shoal("run --T 2 --out straight.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 1 --out resumed.h5" + args).status, 0);
  const Result r = shoal("run --restart resumed.h5 --T 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(identical(path("straight.h5"), path("resumed.h5")));
  EXPECT_EQ(shoal::count_frames(path("resumed.h5")), 11);

}

TEST_F(Cli, spatial_order_is_the_same_run_on_every_thread_count_delaunay_and_restart) {
  // 800 fish (the direct sum) re-sorted every 7 steps: 15 re-sorts in 100 steps.
  const std::string args = " --N 800 --save-every 10 --seed 6 --sort-every 7 --quiet";
  const std::string openmp = args + " --backend openmp";
  ASSERT_EQ(shoal("run --T 1 --out one.h5" + openmp, "OMP_NUM_THREADS=1").status, 0);
  ASSERT_EQ(shoal("run --T 1 --out two.h5" + openmp, "OMP_NUM_THREADS=2").status, 0);
  ASSERT_EQ(shoal("run --T 1 --out serial.h5 --backend serial" + args).status, 0);
  ASSERT_EQ(shoal("run --T 1 --out rebuilt.h5 --delaunay rebuild" + openmp, "OMP_NUM_THREADS=2")
                .status,
            0);
  EXPECT_TRUE(identical(path("one.h5"), path("two.h5")));
  EXPECT_TRUE(identical(path("one.h5"), path("serial.h5")));
  EXPECT_TRUE(identical(path("one.h5"), path("rebuilt.h5"), "/frames"));
  EXPECT_EQ(shoal::read_run_info(path("one.h5")).sort_every, 7);

  // Stopped at step 50, between the re-sorts of steps 49 and 56: the checkpoint holds a
  // shuffled order, and the restart ends in the same file, checkpoint slots included.
  ASSERT_EQ(shoal("run --T 0.5 --out resumed.h5" + args).status, 0);
  const shoal::Checkpoint half = shoal::read_checkpoint(path("resumed.h5"));
  ASSERT_EQ(half.state.step, 50);
  ASSERT_EQ(half.order.size(), 800u);
  std::vector<std::int64_t> sorted = half.order;
  std::sort(sorted.begin(), sorted.end());
  int moved = 0;
  for (std::int64_t k = 0; k < 800; ++k) {
    EXPECT_EQ(sorted[k], k);  // a permutation
    moved += half.order[k] != k;
  }
  EXPECT_GT(moved, 700);  // the disc's index order is not spatial
  Result r = shoal("run --restart resumed.h5 --sort-every 3 --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--sort-every 3 disagrees"), std::string::npos) << r.output;
  r = shoal("run --restart resumed.h5 --T 1 --quiet", "OMP_NUM_THREADS=2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(identical(path("one.h5"), path("resumed.h5")));

  // Index order (the default at 800 fish) is the same physics summed in another order: other
  // rounding, which 100 steps of the school's chaos grow to far below the model's scales.
  ASSERT_EQ(shoal("run --T 1 --out plain.h5 --N 800 --save-every 10 --seed 6 --quiet").status, 0);
  EXPECT_EQ(shoal::read_run_info(path("plain.h5")).sort_every, 0);
  EXPECT_FALSE(identical(path("one.h5"), path("plain.h5"), "/frames/x"));
  const shoal::HostState a = shoal::read_last_frame(path("one.h5"));
  const shoal::HostState b = shoal::read_last_frame(path("plain.h5"));
  double worst = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i)
    worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
  EXPECT_GT(worst, 0.0);
  EXPECT_LE(worst, 1e-8);
}

TEST_F(Cli, a_file_from_before_the_spatial_order_restarts_in_index_order) {
  // Written by shoal before the order (no sort_every, no /checkpoint/slot*/order): N 60, seed 3,
  // T 0.2, save-every 10. Its restart goes on in index order, as that shoal did, and gives the
  // frames of a new run in index order: a swimmer out of place would be off by about a body
  // length. The file was computed on another CPU, whose last bits may differ (SHOAL_NATIVE, and
  // the C library's maths chosen by CPU; seen here: 1e-13 after 40 steps), so not bit for bit:
  // within 1e-9. Restarts bit for bit on one machine are the tests above and below.
  fs::copy_file(std::string(shoal::test::source_folder()) + "/tests/data/before_order_N60_T0.2.h5",
                path("old.h5"));
  EXPECT_TRUE(shoal::read_checkpoint(path("old.h5")).order.empty());
  const Result r = shoal("run --restart old.h5 --T 0.4 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_EQ(shoal("run --N 60 --T 0.4 --save-every 10 --seed 3 --sort-every 0 --out new.h5 "
                  "--quiet")
                .status,
            0);
  const shoal::TrajectoryReader restarted(path("old.h5")), straight(path("new.h5"));
  ASSERT_EQ(restarted.frame_count(), 5);
  ASSERT_EQ(straight.frame_count(), 5);
  for (std::int64_t f = 0; f < 5; ++f) {
    const shoal::HostState a = restarted.frame(f), b = straight.frame(f);
    EXPECT_EQ(a.step, b.step);
    for (std::size_t i = 0; i < 60; ++i) {
      EXPECT_NEAR(a.x[i], b.x[i], 1e-9) << "frame " << f << " swimmer " << i;
      EXPECT_NEAR(a.y[i], b.y[i], 1e-9) << "frame " << f << " swimmer " << i;
      EXPECT_NEAR(a.theta[i], b.theta[i], 1e-9) << "frame " << f << " swimmer " << i;
    }
  }
  const shoal::Checkpoint c = shoal::read_checkpoint(path("old.h5"));
  EXPECT_EQ(c.state.step, 40);
  ASSERT_EQ(c.order.size(), 60u);  // written now, the identity
  for (std::int64_t k = 0; k < 60; ++k) EXPECT_EQ(c.order[k], k);
}

TEST_F(Cli, restart_keeps_an_off_grid_final_frame_and_the_grid_goes_on) {
  // A run to T = 1.05 ends with a frame off its save grid (step 105); a restart to T = 2 keeps
  // it and every other frame, and appends the grid's frames 120, ..., 200, equal to those of a
  // run never stopped.
  const std::string args = " --N 120 --save-every 20 --seed 2 --quiet";
  ASSERT_EQ(shoal("run --T 2 --out straight.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 1.05 --out offgrid.h5" + args).status, 0);
  ASSERT_EQ(shoal::count_frames(path("offgrid.h5")), 7);
  const shoal::HostState off_grid = shoal::read_last_frame(path("offgrid.h5"));
  const Result r = shoal("run --restart offgrid.h5 --T 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  const shoal::TrajectoryReader straight(path("straight.h5")), resumed(path("offgrid.h5"));
  ASSERT_EQ(resumed.frame_count(), 12);
  const std::vector<std::int64_t> steps = {0, 20, 40, 60, 80, 100, 105, 120, 140, 160, 180, 200};
  for (std::int64_t f = 0; f < resumed.frame_count(); ++f) {
    const shoal::HostState got = resumed.frame(f);
    EXPECT_EQ(got.step, steps[std::size_t(f)]) << "frame " << f;
    // Bit for bit: the frame the first run wrote, and the uninterrupted run's frames.
    const shoal::HostState want = got.step == 105 ? off_grid : straight.frame(f < 6 ? f : f - 1);
    EXPECT_EQ(got.x, want.x) << "frame " << f;
    EXPECT_EQ(got.y, want.y) << "frame " << f;
    EXPECT_EQ(got.theta, want.theta) << "frame " << f;
    EXPECT_EQ(got.time, want.time) << "frame " << f;
  }
  const shoal::Checkpoint a = shoal::read_checkpoint(path("straight.h5"));
  const shoal::Checkpoint b = shoal::read_checkpoint(path("offgrid.h5"));
  EXPECT_EQ(a.state.step, b.state.step);
  EXPECT_EQ(b.frame_count, 12);
  EXPECT_EQ(a.state.x, b.state.x);
  EXPECT_EQ(a.state.theta, b.state.theta);
  // A restart with nothing left to do says so, its time as the progress line shows times (the
  // clock is a sum of steps: printed whole, it read t = 444.34000000000003).
  const Result done = shoal("run --restart offgrid.h5 --T 2");
  EXPECT_EQ(done.status, 0) << done.output;
  EXPECT_EQ(done.output, "shoal: 'offgrid.h5' already reaches t = 2.00; nothing to do\n");
}

TEST_F(Cli, interrupted_run_restarted_equals_an_uninterrupted_run_whole_file) {
  // Ctrl-C checkpoints the step it stops at, off the save grid as a rule. After --restart the
  // whole file, the checkpoint slots included, equals h5diff-wise that of a run never stopped.
  // The moments of the signal are fractions of the uninterrupted run's time, so that they fall
  // within a run however fast this machine is (fixed delays went stale as the step got faster).
  const std::string args = " --N 1000 --save-every 10 --seed 6 --quiet";
  const auto began = std::chrono::steady_clock::now();
  ASSERT_EQ(shoal("run --T 4 --out straight.h5" + args).status, 0);
  const double whole_ms = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - began).count();
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> moment(0.3, 0.9);
  // The run's pace differs from the timed one's when other tests share the cores: the moments
  // shrink after a run that ended before its signal and grow after one stopped before it began.
  double pace = 1.0;
  int off_grid = 0;
  for (int attempt = 0; attempt < 12 && off_grid < 2; ++attempt) {
    const std::string file = path("stopped.h5");
    fs::remove(file);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      setenv("OMP_PROC_BIND", "false", 1);
      execl(shoal_executable(), shoal_executable(), "run", "--T", "4", "--out", file.c_str(),
            "--N", "1000", "--save-every", "10", "--seed", "6", "--quiet",
            static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(long(moment(gen) * pace * whole_ms)));
    kill(child, SIGINT);
    int status = 0;
    waitpid(child, &status, 0);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) pace *= 0.6;  // done before the signal
    if (!WIFEXITED(status)) pace *= 1.5;  // killed before its handler was set: too early
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 130) continue;
    const shoal::Checkpoint stop = shoal::read_checkpoint(file);
    if (stop.state.step % 10 != 0) {
      ++off_grid;
      EXPECT_TRUE(stop.interrupted) << "step " << stop.state.step;
    }
    const Result r = shoal("run --restart stopped.h5 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(identical(path("straight.h5"), file))
        << "interrupted at step " << stop.state.step;
  }
  EXPECT_GE(off_grid, 1) << "no interrupt landed off the save grid";
}

TEST_F(Cli, killed_run_leaves_a_readable_file_that_restart_completes) {
  // About a second of run (N = 1000, 400 steps, a frame every 2) to kill at random moments:
  // fractions of the uninterrupted run's time, from before its file exists to near its end.
  const std::string args = " --N 1000 --save-every 2 --seed 4 --quiet";
  const auto began = std::chrono::steady_clock::now();
  ASSERT_EQ(shoal("run --T 4 --out straight.h5" + args).status, 0);
  const double whole_ms = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - began).count();
  std::mt19937 gen(1);
  std::uniform_real_distribution<double> moment(0.02, 0.95);
  int killed_mid_run = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    const std::string file = path("killed.h5");
    fs::remove(file);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      setenv("OMP_PROC_BIND", "false", 1);
      const std::string out = file;
      execl(shoal_executable(), shoal_executable(), "run", "--T", "4", "--out", out.c_str(), "--N",
            "1000", "--save-every", "2", "--seed", "4", "--quiet", static_cast<char*>(nullptr));
      _exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(long(moment(gen) * whole_ms)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    if (!fs::exists(file)) continue;  // killed before the file was renamed into place
    if (WIFSIGNALED(status)) ++killed_mid_run;
    // A plain reader opens it, and the datasets agree on the complete frames.
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0) << "attempt " << attempt;
    H5Fclose(f);
    EXPECT_GE(shoal::count_frames(file), 1);
    EXPECT_NO_THROW(shoal::read_last_frame(file));
    const Result r = shoal("run --restart killed.h5 --quiet");  // to the T it started with
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(identical(path("straight.h5"), file)) << "attempt " << attempt;
  }
  EXPECT_GT(killed_mid_run, 3);
}

TEST_F(Cli, a_second_writer_is_refused_and_a_run_whose_file_is_replaced_stops) {
  // A run opens its file afresh for each frame. Two writers at one path once left files that read
  // as complete, with frames of both: a second writer is refused, and a run whose file another
  // process removed or replaced stops instead of writing into the newcomer.
  ASSERT_EQ(shoal("run --N 100 --T 0.5 --out other.h5 --quiet").status, 0);
  const std::string live = path("live.h5"), log = path("live.log");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    setenv("OMP_PROC_BIND", "false", 1);
    if (!std::freopen(log.c_str(), "w", stderr)) _exit(126);
    execl(shoal_executable(), shoal_executable(), "run", "--N", "300", "--T", "100000",
          "--save-every", "5", "--out", live.c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int waited = 0; !fs::exists(live) && waited < 3000; ++waited)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(live)) << "the run made no file in 30 s";
  const std::string refused = "shoal: error: 'live.h5' is being written by another shoal process";
  for (const char* second : {"run --restart live.h5 --T 0.5 --quiet",
                             "run --N 100 --T 0.5 --out live.h5 --overwrite --quiet"}) {
    const Result r = shoal(second);
    EXPECT_EQ(r.status, 2) << second << "\n" << r.output;
    EXPECT_EQ(r.output.rfind(refused, 0), 0u) << second << "\n" << r.output;
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, WNOHANG), 0) << "the run ended early";
  // As a new run's file comes into place: made elsewhere, renamed over.
  fs::copy_file(path("other.h5"), path("replacement.h5"));
  fs::rename(path("replacement.h5"), live);
  pid_t done = 0;
  for (int waited = 0; (done = waitpid(child, &status, WNOHANG)) == 0 && waited < 6000; ++waited)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (done == 0) {
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
    FAIL() << "the run went on for a minute after its file was replaced";
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << "status " << status;
  std::ifstream in(log);
  const std::string said((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(said.find("'" + live + "' was removed, moved or replaced by another process"),
            std::string::npos) << said;
  EXPECT_TRUE(identical(path("other.h5"), live)) << "the run wrote into the file that replaced its";
}

TEST_F(Cli, sigterm_checkpoints_and_exits_143_like_ctrl_c_exits_130) {
  // 2,000 steps of 1,000 fish: about 2 s on 2 cores, so that the signal lands mid-run (a run to
  // T = 4 ended before the first signal, at 1.5 s, once the flow sums got faster).
  // A signal before the handlers are in place kills the run: the next try waits twice as long.
  const std::string args = " --N 1000 --save-every 25 --seed 4 --quiet";
  ASSERT_EQ(shoal("run --T 20 --out straight.h5" + args).status, 0);
  for (const int signal : {SIGTERM, SIGINT}) {
    const std::string file = path(signal == SIGTERM ? "term.h5" : "int.h5");
    int status = -1;
    for (int delay = 400; delay <= 6400 && status != 128 + signal; delay *= 2) {
      fs::remove(file);
      status = run_and_signal({"--T", "20", "--out", file, "--N", "1000", "--save-every", "25",
                               "--seed", "4", "--quiet"}, signal, delay);
      if (status == 0) break;  // finished before the signal
    }
    ASSERT_EQ(status, 128 + signal) << "signal " << signal;
    EXPECT_LT(shoal::read_checkpoint(file).state.step, 2000);
    const Result r = shoal("run --restart " + file + " --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(identical(path("straight.h5"), file, "/frames"));
  }
}

}  // namespace
