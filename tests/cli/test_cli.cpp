// The `shoal` executable end to end: help and version, a run and its file, restart, bit-identical
// results across thread counts and backends, kill -9, and every bad input of the core issue.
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

#include "cli_fixture.hpp"
#include "shoal/io/trajectory.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Result;
using shoal::test::shoal_executable;
class Cli : public shoal::test::CliFixture {};

/// Writes /frames/x, /frames/y, /frames/theta (one frame) and nothing else: a hand-made init file.
void write_minimal_init(const std::string& file, const std::vector<double>& x,
                        const std::vector<double>& y, const std::vector<double>& theta) {
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t g = H5Gcreate2(f, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t dims[2] = {1, x.size()};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const std::pair<const char*, const std::vector<double>*> columns[] = {
      {"x", &x}, {"y", &y}, {"theta", &theta}};
  for (const auto& [name, values] : columns) {
    const hid_t d = H5Dcreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values->data());
    H5Dclose(d);
  }
  H5Sclose(space);
  H5Gclose(g);
  H5Fclose(f);
}

std::vector<double> ring(int n, double radius) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(radius * std::cos(2 * M_PI * i / n));
  return v;
}
std::vector<double> ring_y(int n, double radius) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(radius * std::sin(2 * M_PI * i / n));
  return v;
}

TEST_F(Cli, help_and_version) {
  Result r = shoal("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("run"), std::string::npos);
  r = shoal("run --help");
  EXPECT_EQ(r.status, 0);
  for (const char* option : {"--config", "--N", "--Ia", "--In", "--If", "--gamma", "--dt", "--T",
                             "--seed", "--init", "--out", "--overwrite", "--save-every",
                             "--checkpoint-every", "--restart", "--delaunay", "--flow",
                             "--flow-tol", "--overlap"}) {
    EXPECT_NE(r.output.find(option), std::string::npos) << option;
  }
  r = shoal("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("shoal"), std::string::npos);
  EXPECT_NE(r.output.find("Kokkos"), std::string::npos);
  EXPECT_NE(r.output.find("OpenMP"), std::string::npos);
  EXPECT_FALSE(fs::exists(path("shoal-run.h5")));
}

TEST_F(Cli, run_writes_the_trajectory_and_reports) {
  const Result r = shoal("run --N 60 --T 0.55 --save-every 10 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("ms/step"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("55 steps of 60 swimmers"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("polarization_mean_last80 "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(mean P over the last 5 of 7 frames; over all: "), std::string::npos)
      << r.output;
  const std::string file = path("shoal-run.h5");
  // Frames at steps 0, 10, ..., 50 and the final one at 55.
  EXPECT_EQ(shoal::count_frames(file), 7);
  const shoal::RunInfo info = shoal::read_run_info(file);
  EXPECT_EQ(info.N, 60);
  EXPECT_EQ(info.seed, 3u);
  EXPECT_EQ(info.params.I_a, 9.0);
  EXPECT_EQ(info.params.dt, 0.01);
  EXPECT_EQ(info.T, 0.55);
  const shoal::HostState last = shoal::read_last_frame(file);
  EXPECT_EQ(last.step, 55);
  EXPECT_DOUBLE_EQ(last.time, 0.55);
  EXPECT_EQ(shoal::read_checkpoint(file).state.step, 55);
  for (const char* leftover : {".tmp"}) {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      EXPECT_EQ(entry.path().string().find(leftover), std::string::npos) << entry.path();
    }
  }
}

TEST_F(Cli, config_file_gives_the_options_and_flags_win) {
  std::ofstream(path("run.toml")) << "N = 40\nT = 0.2\nIa = 4.5\nseed = 8\n";
  const Result r = shoal("run --config run.toml --Ia 7 --out c.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  const shoal::RunInfo info = shoal::read_run_info(path("c.h5"));
  EXPECT_EQ(info.N, 40);
  EXPECT_EQ(info.seed, 8u);
  EXPECT_EQ(info.params.I_a, 7.0);
  EXPECT_EQ(shoal::read_last_frame(path("c.h5")).step, 20);
}

TEST_F(Cli, same_seed_is_bit_identical_across_threads_and_backends) {
  const std::string args = " --N 300 --T 0.5 --save-every 10 --seed 5 --quiet";
  // The CPU backends by name, so that this holds in a CUDA build too (whose default is the GPU).
  ASSERT_EQ(shoal("run --out one.h5 --backend openmp" + args, "OMP_NUM_THREADS=1").status, 0);
  ASSERT_EQ(shoal("run --out two.h5 --backend openmp" + args, "OMP_NUM_THREADS=2").status, 0);
  ASSERT_EQ(shoal("run --out serial.h5 --backend serial" + args).status, 0);
  EXPECT_TRUE(identical(path("one.h5"), path("two.h5")));
  EXPECT_TRUE(identical(path("one.h5"), path("serial.h5")));
  // ...and a different seed is not.
  ASSERT_EQ(shoal("run --out other.h5 --N 300 --T 0.5 --save-every 10 --seed 6 --quiet").status,
            0);
  EXPECT_FALSE(identical(path("one.h5"), path("other.h5"), "/frames/theta"));
}

TEST_F(Cli, delaunay_repair_and_rebuild_are_bit_identical) {
  // 400 steps of 500 fish: the repair flips, moves fish one at a time and crosses the hull.
  const std::string args = " --N 500 --T 4 --save-every 20 --seed 9 --quiet";
  ASSERT_EQ(shoal("run --out rebuilt.h5 --delaunay rebuild" + args).status, 0);
  ASSERT_EQ(shoal("run --out repaired.h5 --delaunay repair" + args).status, 0);
  ASSERT_EQ(shoal("run --out default.h5" + args).status, 0);
  // The numbers (the root attribute `delaunay` records the choice, so it differs).
  EXPECT_TRUE(identical(path("rebuilt.h5"), path("repaired.h5"), "/frames"));
  EXPECT_TRUE(identical(path("rebuilt.h5"), path("default.h5"), "/frames"));
  EXPECT_TRUE(identical(path("repaired.h5"), path("default.h5")));
  EXPECT_EQ(shoal::read_run_info(path("rebuilt.h5")).delaunay, "rebuild");
  EXPECT_EQ(shoal::read_run_info(path("default.h5")).delaunay, "repair");
  std::ofstream(path("rebuild.toml")) << "delaunay = \"rebuild\"\n";
  ASSERT_EQ(shoal("run --config rebuild.toml --out config.h5" + args).status, 0);
  EXPECT_TRUE(identical(path("rebuilt.h5"), path("config.h5")));
}

TEST_F(Cli, overlap_of_the_delaunay_and_the_flow_gives_the_same_run) {
  // 5,000 fish take the FMM and the repair's threaded search; off is the CPU's default.
  const std::string args = " --N 5000 --T 0.3 --save-every 1 --seed 8 --quiet";
  ASSERT_EQ(shoal("run --out off.h5 --overlap off" + args).status, 0);
  ASSERT_EQ(shoal("run --out on.h5 --overlap on" + args, "OMP_NUM_THREADS=2").status, 0);
  ASSERT_EQ(shoal("run --out auto.h5" + args).status, 0);
  EXPECT_TRUE(identical(path("off.h5"), path("on.h5")));
  EXPECT_TRUE(identical(path("off.h5"), path("auto.h5")));
  EXPECT_EQ(shoal::read_run_info(path("on.h5")).flow, "fmm");  // auto at 5,000 fish
}

TEST_F(Cli, flow_fmm_and_flow_direct_agree_after_100_steps) {
  // N = 2000, 100 steps: the FMM at its default tolerance (1e-10) against the direct sum, to
  // 1e-8 in every position; the config file's key is the flag's name; fmm is bit-identical
  // across thread counts like the rest.
  const std::string args = " --N 2000 --T 1 --save-every 100 --seed 4 --quiet";
  ASSERT_EQ(shoal("run --out direct.h5 --flow direct" + args).status, 0);
  ASSERT_EQ(shoal("run --out fmm.h5 --flow fmm --flow-tol 1e-10" + args, "OMP_NUM_THREADS=2").status, 0);
  std::ofstream(path("fmm.toml")) << "flow = \"fmm\"\n";
  ASSERT_EQ(shoal("run --config fmm.toml --out fmm1.h5" + args, "OMP_NUM_THREADS=1").status, 0);
  EXPECT_TRUE(identical(path("fmm.h5"), path("fmm1.h5")));
  const shoal::HostState a = shoal::read_last_frame(path("direct.h5"));
  const shoal::HostState b = shoal::read_last_frame(path("fmm.h5"));
  ASSERT_EQ(a.step, 100);
  ASSERT_EQ(b.step, 100);
  double worst = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    worst = std::max(worst, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
  }
  EXPECT_LE(worst, 1e-8);
  EXPECT_FALSE(identical(path("direct.h5"), path("fmm.h5"), "/frames/x"));  // a different sum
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
  // At 600 fish `--flow auto` is the direct sum; a run started with the FMM must go on with it.
  const std::string args = " --N 600 --save-every 10 --seed 3 --quiet";
  ASSERT_EQ(shoal("run --T 1 --flow fmm --flow-tol 1e-6 --out straight.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 0.5 --flow fmm --flow-tol 1e-6 --out resumed.h5" + args).status, 0);
  const shoal::RunInfo info = shoal::read_run_info(path("resumed.h5"));
  EXPECT_EQ(info.flow, "fmm");
  EXPECT_EQ(info.flow_tol, 1e-6);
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
  int off_grid = 0;
  for (int attempt = 0; attempt < 8 && off_grid < 2; ++attempt) {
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
    std::this_thread::sleep_for(std::chrono::milliseconds(long(moment(gen) * whole_ms)));
    kill(child, SIGINT);
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 130) continue;  // too early, or done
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

TEST_F(Cli, flow_switch_distance_is_recorded_kept_by_a_restart_and_another_refused) {
  const std::string args = " --N 80 --save-every 10 --seed 4 --If 0.05 --quiet";
  ASSERT_EQ(shoal("run --T 0.4 --flow-switch-distance 0.1 --out straight.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 0.2 --flow-switch-distance 0.1 --out resumed.h5" + args).status, 0);
  EXPECT_EQ(shoal::read_run_info(path("straight.h5")).params.flow_switch_distance, 0.1);
  // Another H is refused, and the file is left as it was.
  Result r = shoal("run --restart resumed.h5 --T 0.4 --flow-switch-distance 0.05 --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--flow-switch-distance 0.05 disagrees with the restart file"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(shoal::count_frames(path("resumed.h5")), 3);
  // Without the option the restart goes on with the file's H: the run never interrupted.
  r = shoal("run --restart resumed.h5 --T 0.4 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(identical(path("straight.h5"), path("resumed.h5")));
  // The switch changes the run; H = 0 is the run without the option, bit for bit.
  ASSERT_EQ(shoal("run --T 0.4 --out plain.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --T 0.4 --flow-switch-distance 0 --out zero.h5" + args).status, 0);
  EXPECT_FALSE(identical(path("straight.h5"), path("plain.h5"), "/frames/x"));
  EXPECT_TRUE(identical(path("plain.h5"), path("zero.h5"), "/frames"));
  EXPECT_EQ(shoal::read_run_info(path("plain.h5")).params.flow_switch_distance, 0.0);
  // --init takes the new run's value, not its source's.
  ASSERT_EQ(shoal("run --init straight.h5 --T 0.1 --out from.h5 --quiet").status, 0);
  EXPECT_EQ(shoal::read_run_info(path("from.h5")).params.flow_switch_distance, 0.0);
  ASSERT_EQ(shoal("run --init straight.h5 --T 0.1 --flow-switch-distance 0.06 --out from6.h5 "
                  "--quiet")
                .status,
            0);
  EXPECT_EQ(shoal::read_run_info(path("from6.h5")).params.flow_switch_distance, 0.06);
  // Bad values: a clear message, exit 2, nothing written.
  for (const char* bad : {"-0.1", "inf", "nan"}) {
    r = shoal(std::string("run --T 0.1 --out bad.h5 --flow-switch-distance ") + bad + args);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.output.find("--flow-switch-distance must be"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(path("bad.h5")));
  }
  // A file from before the record: H = 0 and random headings.
  fs::copy_file(std::string(shoal::test::source_folder()) + "/tests/data/before_order_N60_T0.2.h5",
                path("old.h5"));
  const shoal::RunInfo old = shoal::read_run_info(path("old.h5"));
  EXPECT_EQ(old.params.flow_switch_distance, 0.0);
  EXPECT_EQ(old.initial_headings, "random");
}

TEST_F(Cli, aligned_initial_headings_are_zero_on_the_positions_of_the_random_start) {
  const std::string args = " --N 200 --T 0.2 --save-every 10 --seed 8 --quiet";
  ASSERT_EQ(shoal("run --initial-headings aligned --out aligned.h5" + args).status, 0);
  ASSERT_EQ(shoal("run --out random.h5" + args).status, 0);
  const shoal::TrajectoryReader aligned(path("aligned.h5")), random(path("random.h5"));
  const shoal::HostState a = aligned.frame(0), b = random.frame(0);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  int nonzero = 0, spread = 0;
  for (std::size_t i = 0; i < a.theta.size(); ++i) {
    nonzero += a.theta[i] != 0.0;
    spread += std::abs(b.theta[i]) > 0.1;
  }
  EXPECT_EQ(nonzero, 0);
  EXPECT_GT(spread, 150);  // the random start's headings are not aligned
  EXPECT_EQ(aligned.info().initial_headings, "aligned");
  EXPECT_EQ(random.info().initial_headings, "random");
  // A restart keeps the record, and refuses another.
  ASSERT_EQ(shoal("run --initial-headings aligned --N 200 --T 0.1 --save-every 10 --seed 8 "
                  "--out half.h5 --quiet")
                .status,
            0);
  Result r = shoal("run --restart half.h5 --T 0.2 --initial-headings random --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--initial-headings random disagrees with the restart file"),
            std::string::npos)
      << r.output;
  r = shoal("run --restart half.h5 --T 0.2 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("half.h5")).initial_headings, "aligned");
  EXPECT_TRUE(identical(path("aligned.h5"), path("half.h5"), "/frames"));
  // A run from --init has the file's headings: aligned ones would be dropped, so refused.
  r = shoal("run --init aligned.h5 --initial-headings aligned --T 0.1 --out from.h5 --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("a run from --init takes the init file's headings"), std::string::npos)
      << r.output;
  ASSERT_EQ(shoal("run --init aligned.h5 --T 0.1 --out from.h5 --quiet").status, 0);
  EXPECT_EQ(shoal::read_run_info(path("from.h5")).initial_headings, "");
  r = shoal("run --restart from.h5 --T 0.2 --initial-headings aligned --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("whose run started from the init file's headings"), std::string::npos)
      << r.output;
  r = shoal("run --initial-headings parallel --out bad.h5" + args);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--initial-headings must be one of random, aligned"), std::string::npos)
      << r.output;
}

TEST_F(Cli, init_starts_from_the_last_frame_of_a_file) {
  write_minimal_init(path("init.h5"), ring(30, 3.0), ring_y(30, 3.0), std::vector<double>(30, 0.2));
  Result r = shoal("run --init init.h5 --T 0.1 --out from-init.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("from-init.h5")).N, 30);
  const shoal::HostState first = shoal::read_last_frame(path("init.h5"));
  EXPECT_EQ(first.x, ring(30, 3.0));
  // From a finished run: its last frame, with the clock back at zero.
  r = shoal("run --init from-init.h5 --T 0.1 --out again.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_last_frame(path("again.h5")).step, 10);
}

TEST_F(Cli, paths_in_a_config_file_are_from_its_folder_and_the_init_file_is_kept_as_given) {
  // A config file's paths resolved from the working folder, a study file's from the study: a
  // config file's now resolve from its folder, the command line's from the working folder.
  fs::create_directories(path("sub"));
  ASSERT_EQ(shoal("run --N 30 --T 0.2 --save-every 10 --quiet --out sub/source.h5").status, 0);
  std::ofstream(path("sub/c.toml")) << "init = \"source.h5\"\nout = \"next.h5\"\nT = 0.1\n"
                                       "quiet = true\n[analyze]\nout = \"next.analysis.h5\"\n"
                                       "json = \"next.summary.json\"\nclusters = false\n"
                                       "correlation = false\nquiet = true\n";
  Result r = shoal("run --config sub/c.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("sub/next.h5")));
  EXPECT_FALSE(fs::exists(path("next.h5")));
  shoal::RunInfo info = shoal::read_run_info(path("sub/next.h5"));
  EXPECT_EQ(info.init.file, fs::absolute(path("sub/source.h5")).lexically_normal().string());
  EXPECT_EQ(info.init.file_given, "sub/source.h5");  // from the working folder the run ran in
  r = shoal("analyze sub/next.h5 --config sub/c.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("sub/next.analysis.h5")));
  EXPECT_TRUE(fs::exists(path("sub/next.summary.json")));
  // The command line's paths are from the working folder, and win.
  r = shoal("run --config sub/c.toml --init ./sub/../sub/source.h5 --out here.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  info = shoal::read_run_info(path("here.h5"));
  EXPECT_EQ(info.init.file_given, "./sub/../sub/source.h5");
  EXPECT_EQ(info.init.file, fs::absolute(path("sub/source.h5")).lexically_normal().string());
  // An absolute path in a config file stays as it is; a missing file is named as resolved.
  std::ofstream(path("sub/abs.toml")) << "init = \"" << path("sub/source.h5") << "\"\nout = \""
                                      << path("abs.h5") << "\"\nT = 0.1\nquiet = true\n";
  ASSERT_EQ(shoal("run --config sub/abs.toml").status, 0);
  EXPECT_EQ(shoal::read_run_info(path("abs.h5")).init.file_given, path("sub/source.h5"));
  std::ofstream(path("sub/none.toml")) << "init = \"none.h5\"\n";
  r = shoal("run --config sub/none.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: init file 'sub/none.h5' does not exist\n");
}

TEST_F(Cli, init_records_its_source_draws_fresh_noise_and_spares_its_source) {
  ASSERT_EQ(shoal("run --N 50 --T 0.3 --save-every 10 --seed 4 --quiet --out source.h5").status, 0);
  ASSERT_EQ(shoal("run --init source.h5 --T 0.2 --quiet --out a.h5").status, 0);
  ASSERT_EQ(shoal("run --init source.h5 --T 0.2 --quiet --out b.h5").status, 0);
  const shoal::RunInfo a = shoal::read_run_info(path("a.h5"));
  EXPECT_EQ(a.init.file, fs::absolute(path("source.h5")).lexically_normal().string());
  EXPECT_EQ(a.init.frame, 3);  // frames at steps 0, 10, 20, 30
  EXPECT_EQ(a.init.step, 30);
  EXPECT_DOUBLE_EQ(a.init.time, 0.3);
  EXPECT_TRUE(a.init.has_seed);
  EXPECT_EQ(a.init.seed, 4u);
  // Fresh noise, reproducibly: a seed derived from the source's seed and step, recorded.
  EXPECT_EQ(a.seed_origin, "derived");
  EXPECT_EQ(a.seed, shoal::init_seed_for(4, 30));
  EXPECT_TRUE(identical(path("a.h5"), path("b.h5")));
  // Given a seed, it is used: the source's own seed replays the source's noise from step 0 on.
  ASSERT_EQ(shoal("run --init source.h5 --T 0.2 --seed 4 --quiet --out given.h5").status, 0);
  const shoal::RunInfo given = shoal::read_run_info(path("given.h5"));
  EXPECT_EQ(given.seed, 4u);
  EXPECT_EQ(given.seed_origin, "given");
  EXPECT_FALSE(identical(path("a.h5"), path("given.h5"), "/frames/theta"));
  EXPECT_EQ(shoal::read_run_info(path("source.h5")).seed_origin, "given");
  EXPECT_TRUE(shoal::read_run_info(path("source.h5")).init.file.empty());
  // It refuses to overwrite its own source, however the path is spelt.
  for (const std::string& out : {std::string("source.h5"), std::string("./source.h5")}) {
    const Result r = shoal("run --init source.h5 --out " + out + " --overwrite --T 0.1");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("init file itself"), std::string::npos) << r.output;
  }
  EXPECT_EQ(shoal::count_frames(path("source.h5")), 4);
  EXPECT_EQ(shoal::read_last_frame(path("source.h5")).step, 30);
}

TEST_F(Cli, progress_shows_the_step_time_and_a_restart_says_appended_with_the_whole_runs_p) {
  // dt = 0.005 needs three decimals (t 0.02 and t 0.025 differ); the final line of a restart
  // says it appended, and its mean P is over every frame of the run, not only the new ones.
  Result r = shoal("run --N 30 --T 0.015 --dt 0.005 --save-every 1 --out fine.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("t 0.015 "), std::string::npos) << r.output;
  ASSERT_EQ(shoal("run --N 40 --T 0.1 --save-every 5 --seed 3 --quiet --out r.h5").status, 0);
  r = shoal("run --restart r.h5 --T 0.2");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("appended to"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("over the last 4 of the whole run's 5 frames"), std::string::npos)
      << r.output;
  std::vector<double> p(5);
  {
    const hid_t f = H5Fopen(path("r.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "/frames/polarization", H5P_DEFAULT);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data());
    H5Dclose(d);
    H5Fclose(f);
  }
  char expected[128];
  std::snprintf(expected, sizeof expected, "polarization_mean_last80 %.4f (",
                (p[1] + p[2] + p[3] + p[4]) / 4);
  EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  std::snprintf(expected, sizeof expected, "over all: %.4f)",
                (p[0] + p[1] + p[2] + p[3] + p[4]) / 5);
  EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
}

TEST_F(Cli, the_final_line_gives_the_analysis_p_under_its_name_and_counts_in_the_singular) {
  // The final line's P was the mean over every frame, the summary's polarization_mean_last80 the
  // mean over the last 80 %: the line now gives the latter under that name, then the former.
  Result r = shoal("run --N 50 --T 0.9 --save-every 10 --seed 4 --out p.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_EQ(shoal("analyze p.h5 --quiet --no-clusters --no-correlation").status, 0);
  std::ifstream json(path("p.summary.json"));
  std::stringstream summary;
  summary << json.rdbuf();
  const std::string key = "\"polarization_mean_last80\": ";
  const std::size_t at = summary.str().find(key);
  ASSERT_NE(at, std::string::npos) << summary.str();
  const double analysed = std::stod(summary.str().substr(at + key.size()));
  char expected[64];
  std::snprintf(expected, sizeof expected,
                "polarization_mean_last80 %.4f (mean P over the last 8 of 10 frames", analysed);
  EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  // One step, one swimmer: "1 step of 1 swimmer", not "1 steps of 1 swimmers".
  write_minimal_init(path("one.h5"), {0.0}, {0.0}, {0.0});
  r = shoal("run --init one.h5 --T 0.01 --out one-step.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("shoal: 1 step of 1 swimmer in "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the last 1 of 2 frames"), std::string::npos) << r.output;
  r = shoal("run --init one.h5 --N 2 --T 0.01 --out two.h5");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("which holds 1 swimmer\n"), std::string::npos) << r.output;
}

TEST_F(Cli, non_finite_state_stops_the_run_and_keeps_the_file) {
  // Two swimmers 1e-3 apart with an enormous dipole: the flow overflows at once.
  write_minimal_init(path("close.h5"), {0.0, 1e-3, 5.0}, {0.0, 0.0, 1.0}, {0.0, 1.0, 2.0});
  const Result r = shoal("run --init close.h5 --If 1e305 --T 1 --out blowup.h5 --quiet");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("non-finite"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("step"), std::string::npos) << r.output;
  EXPECT_GE(shoal::count_frames(path("blowup.h5")), 1);
  EXPECT_NO_THROW(shoal::read_checkpoint(path("blowup.h5")));
}

struct BadInput {
  std::string args, message;
};

TEST_F(Cli, bad_input_is_refused_with_status_2_and_no_file) {
  std::ofstream(path("text.h5")) << "not hdf5\n";
  const hid_t f = H5Fcreate(path("foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(f);
  write_minimal_init(path("coincident.h5"), {0.0, 1.0, 1.0}, {0.0, 2.0, 2.0}, {0.0, 0.0, 0.0});
  write_minimal_init(path("nan.h5"), {0.0, 1.0, std::nan("")}, {0.0, 2.0, 3.0}, {0.0, 0.0, 0.0});
  write_minimal_init(path("init3.h5"), {0.0, 1.0, 2.0}, {0.0, 2.0, 0.5}, {0.0, 0.0, 0.0});
  ASSERT_EQ(shoal("run --N 20 --T 0.1 --out done.h5 --quiet").status, 0);
  std::ofstream(path("unknown.toml")) << "N = 10\ncolour = 3\n";

  const std::vector<BadInput> cases = {
      {"run --N 0", "--N"},
      {"run --N abc", "--N"},
      {"run --T ten", "--T"},
      {"run --In -1", "--In"},
      {"run --If nan", "--If"},
      {"run --dt inf", "--dt"},
      {"run --T -1", "--T"},
      {"run --dt -0.01", "--dt"},
      {"run --dt 2 --T 1", "--dt"},
      {"run --gamma 1.5", "--gamma"},
      {"run --gamma -0.1", "--gamma"},
      {"run --save-every 0", "--save-every"},
      {"run --checkpoint-every 0", "--checkpoint-every"},
      {"run --bogus 3", "--bogus"},
      {"frobnicate", "frobnicate"},
      {"run --init missing.h5", "missing.h5"},
      {"run --init text.h5", "text.h5"},
      {"run --init foreign.h5", "foreign.h5"},
      {"run --init coincident.h5", "same position"},
      {"run --init nan.h5", "non-finite"},
      {"run --init init3.h5 --N 4", "--N"},
      {"run --restart missing.h5", "missing.h5"},
      {"run --restart text.h5", "text.h5"},
      {"run --restart foreign.h5", "foreign.h5"},
      {"run --restart done.h5 --Ia 3", "--Ia"},
      {"run --restart done.h5 --N 21", "--N"},
      {"run --restart done.h5 --seed 9", "--seed"},
      {"run --restart done.h5 --T 0.05", "--T"},
      {"run --config missing.toml", "missing.toml"},
      {"run --config unknown.toml", "colour"},
      {"run --restart done.h5 --out other.h5", "--out"},
      {"run --delaunay bogus", "--delaunay"},
      {"run --delaunay Repair", "--delaunay"},
      {"run --flow bogus", "--flow"},
      {"run --flow-tol 0", "--flow-tol"},
      {"run --flow-tol nan", "--flow-tol"},
      {"run --flow-tol -1e-6", "--flow-tol"},
      {"run --flow-tol 1e-40", "--flow-tol"},
      {"run --overlap sideways", "--overlap"},
  };
  for (const BadInput& c : cases) {
    const bool restart = c.args.find("--restart") != std::string::npos;
    const Result r = shoal(c.args + (restart ? "" : " --out new.h5"));
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(path("new.h5"))) << c.args;
  }
  // The restart file of a refused restart is untouched.
  ASSERT_EQ(shoal("run --N 20 --T 0.1 --out reference.h5 --quiet").status, 0);
  EXPECT_TRUE(identical(path("done.h5"), path("reference.h5")));
}

TEST_F(Cli, existing_output_is_kept_unless_overwrite) {
  std::ofstream(path("keep.h5")) << "precious";
  Result r = shoal("run --N 10 --T 0.1 --out keep.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
  std::ifstream in(path("keep.h5"));
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  r = shoal("run --N 10 --T 0.1 --out keep.h5 --overwrite --quiet");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("keep.h5")).N, 10);
}


// Issue 14, part 1: the defects and the polish of the command line, each checked as a user meets it.

/// Runs shoal with OMP_PROC_BIND and OMP_PLACES unset (as a user's shell has them).
Result shoal_unbound(const std::string& dir, const std::string& args) {
  const std::string log = dir + "/unbound.log";
  const std::string cmd = "cd '" + dir + "' && env -u OMP_PROC_BIND -u OMP_PLACES " +
                          std::string(shoal_executable()) + " " + args + " > '" + log + "' 2>&1";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text.str()};
}

int lines_of(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

TEST_F(Cli, config_booleans_work_as_documented) {  // defect 1
  std::ofstream(path("run.toml")) << "N = 30\nT = 0.1\noverwrite = true\nquiet = true\n";
  std::ofstream(path("shoal-run.h5")) << "an old file";
  Result r = shoal("run --config run.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");  // quiet
  EXPECT_EQ(shoal::read_run_info(path("shoal-run.h5")).N, 30);  // overwritten
  // Under [run], and false as well as true; a flag still wins over the file.
  std::ofstream(path("run2.toml")) << "[run]\nN = 20\nT = 0.1\noverwrite = false\n";
  r = shoal("run --config run2.toml --quiet");
  EXPECT_EQ(r.status, 2) << r.output;  // not overwritten
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("shoal-run.h5")).N, 30);
  r = shoal("run --config run2.toml --overwrite --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("shoal-run.h5")).N, 20);
}

TEST_F(Cli, seeds_out_of_range_are_refused) {  // defect 3
  for (const char* seed : {"-1", "18446744073709551615", "18446744073709551616",
                           "99999999999999999999999"}) {
    const Result r = shoal(std::string("run --N 10 --T 0.01 --out s.h5 --seed ") + seed);
    EXPECT_EQ(r.status, 2) << seed << "\n" << r.output;
    EXPECT_EQ(r.output, std::string("shoal: error: --seed must be from 0 to 9223372036854775807 (got ") +
                            seed + ")\n");
    EXPECT_FALSE(fs::exists(path("s.h5")));
  }
  const Result r = shoal("run --N 10 --T 0.01 --out s.h5 --quiet --seed 9223372036854775807");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("s.h5")).seed, 9223372036854775807ull);
}

TEST_F(Cli, an_output_in_a_missing_or_read_only_folder_is_one_line_before_any_work) {  // defect 9
  Result r = shoal("run --N 10 --T 0.01 --out nodir/a.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: cannot write --out 'nodir/a.h5': no such folder 'nodir'\n");
  ASSERT_EQ(shoal("run --N 10 --T 0.01 --out a.h5 --quiet").status, 0);
  r = shoal("analyze a.h5 --out nodir/a.analysis.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output,
            "shoal: error: cannot write --out 'nodir/a.analysis.h5': no such folder 'nodir'\n");
  r = shoal("analyze a.h5 --json nodir/a.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: cannot write --json 'nodir/a.json': no such folder 'nodir'\n");
  EXPECT_FALSE(fs::exists(path("a.analysis.h5")));
  fs::create_directory(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  if (geteuid() == 0) GTEST_SKIP() << "root writes into a read-only folder";
  r = shoal("run --N 10 --T 0.01 --out ro/a.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: cannot write --out 'ro/a.h5': Permission denied in folder 'ro'\n");
  r = shoal("analyze a.h5 --out ro/a.analysis.h5 --json ro/a.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(lines_of(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("'ro/a.analysis.h5': Permission denied"), std::string::npos) << r.output;
}

TEST_F(Cli, a_T_that_is_not_a_multiple_of_dt_is_refused) {  // defect 10
  Result r = shoal("run --N 10 --T 0.016 --out t.h5");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: --T 0.016 is not a multiple of --dt 0.01 (1.6 steps): give "
                      "--T 0.01 or 0.02\n");
  EXPECT_FALSE(fs::exists(path("t.h5")));
  // Decimal round-off is not a remainder: 0.3 / 0.1 = 2.9999999999999996 is 3 steps.
  r = shoal("run --N 10 --dt 0.1 --T 0.3 --save-every 1 --out t.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_last_frame(path("t.h5")).step, 3);
  EXPECT_EQ(shoal::read_run_info(path("t.h5")).T, 0.3);
  ASSERT_EQ(shoal("run --N 10 --T 0.04 --out four.h5 --quiet").status, 0);
  r = shoal("run --restart four.h5 --T 0.045");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: --T 0.045 is not a multiple of the restart file's dt 0.01: "
                      "give --T 0.04 or 0.05\n");
  r = shoal("run --restart four.h5 --T 1e300");  // more steps than an int64 holds
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: --T 1e+300 is 1e+302 steps of the restart file's dt 0.01, "
                      "more than a run may take (2^53)\n");
  EXPECT_EQ(shoal::read_run_info(path("four.h5")).T, 0.04);
}

TEST_F(Cli, no_kokkos_warning_and_quiet_means_nothing_but_errors) {
  Result r = shoal_unbound(dir_.string(), "run --N 20 --T 0.05 --out w.h5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("OMP_PROC_BIND"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("WARNING"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote 'w.h5'"), std::string::npos) << r.output;
  r = shoal_unbound(dir_.string(), "run --N 20 --T 0.05 --out q.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");
  r = shoal_unbound(dir_.string(), "run --restart q.h5 --quiet");  // nothing to do
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");
  r = shoal_unbound(dir_.string(), "analyze q.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");
  r = shoal_unbound(dir_.string(), "--version");
  EXPECT_EQ(lines_of(r.output), 1) << r.output;
  // --kokkos-threads is ours to check and Kokkos's to use.
  r = shoal_unbound(dir_.string(), "run --N 20 --T 0.05 --out k.h5 --quiet --kokkos-threads=1");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");
  EXPECT_TRUE(identical(path("q.h5"), path("k.h5")));
}

TEST_F(Cli, unknown_options_and_keys_name_the_nearest_known_one) {
  Result r = shoal("run --n 500");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: unknown option --n; did you mean --N? (shoal run --help)\n");
  r = shoal("analyze run.h5 --min-cluster 3");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: unknown option --min-cluster; did you mean "
                      "--min-cluster-size? (shoal analyze --help)\n");
  std::ofstream(path("typo.toml")) << "N = 20\nsave_every = 5\n";
  r = shoal("run --config typo.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: unknown key 'save_every' in config file 'typo.toml'; did you "
                      "mean 'save-every'?\n");
  std::ofstream(path("twice.toml")) << "N = 20\n[run]\nN = 30\n";
  r = shoal("run --config twice.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: key 'N' given twice in config file 'twice.toml': at the top "
                      "level and in [run]\n");
  std::ofstream(path("type.toml")) << "N = \"20\"\n";
  r = shoal("run --config type.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: key 'N' in config file 'type.toml' must be an integer (got '20')\n");
  r = shoal("run --N 10 --N 20");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: --N given twice (shoal run --help)\n");
  r = shoal("rnu");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: unknown command 'rnu'; did you mean 'run'? (shoal --help)\n");
  EXPECT_FALSE(fs::exists(path("shoal-run.h5")));
}

TEST_F(Cli, a_bare_shoal_prints_the_help_and_exits_2) {
  const Result r = shoal("");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output.rfind("Usage: shoal COMMAND [OPTIONS]", 0), 0u) << r.output;
  EXPECT_NE(r.output.find("run"), std::string::npos);
  EXPECT_NE(r.output.find("analyze"), std::string::npos);
}

TEST_F(Cli, help_names_the_command_with_units_ranges_and_no_artefacts) {
  for (const std::string command : {"run", "analyze"}) {
    const Result r = shoal(command + " --help");
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.output.rfind("Usage: shoal " + command, 0), 0u) << r.output;
    for (const char* artefact : {"{false}", "{true}", "BOOLEAN", "=1", "TEXT:", "[Option"})
      EXPECT_EQ(r.output.find(artefact), std::string::npos) << artefact << "\n" << r.output;
    EXPECT_NE(r.output.find("--kokkos-threads"), std::string::npos);
    EXPECT_NE(r.output.find("--config FILE"), std::string::npos);
  }
  const std::string help = shoal("run --help").output;
  // Each physical option with its units and its range.
  for (const char* line : {"--Ia REAL", "--In REAL", "--If REAL", "--dt REAL", "--T REAL"}) {
    const std::size_t at = help.find(line);
    ASSERT_NE(at, std::string::npos) << line;
    const std::string row = help.substr(at, help.find('\n', at) - at);
    EXPECT_NE(row.find("time)"), std::string::npos) << row;
  }
  EXPECT_NE(help.find("time step (time); in (0, 1]; default 0.01"), std::string::npos) << help;
  EXPECT_NE(help.find("alignment intensity I_a (1/time); at least 0; default 9"), std::string::npos);
  EXPECT_NE(help.find("frontal bias of the visual weight; in [0, 1]; default 1"), std::string::npos);
  EXPECT_NE(shoal("analyze --help").output.find("--no-clusters"), std::string::npos);
}

TEST_F(Cli, one_range_rule_for_every_parameter) {
  for (const char* bad : {"--Ia -1", "--In -1", "--If -1", "--dt 1000", "--dt 0", "--gamma 2",
                          "--N 0", "--N 3000000000", "--save-every 0", "--flow-tol 1"}) {
    const Result r = shoal(std::string("run --out r.h5 ") + bad);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
    const std::string flag = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_EQ(r.output.rfind("shoal: error: " + flag + " must be ", 0), 0u) << r.output;
    EXPECT_FALSE(fs::exists(path("r.h5")));
  }
  ASSERT_EQ(shoal("run --N 10 --T 0.01 --out a.h5 --quiet").status, 0);
  const Result r = shoal("analyze a.h5 --turn 0:0.01 --turn-max-lag 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: --turn-max-lag must be positive (got 0)\n");
}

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

TEST_F(Cli, one_config_file_holds_run_and_analyze_tables) {
  std::ofstream(path("both.toml")) << "[run]\nN = 40\nT = 0.2\nsave-every = 5\nquiet = true\n"
                                      "[analyze]\nevery = 2\nclusters = false\nquiet = true\n";
  Result r = shoal("run --config both.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(shoal::read_run_info(path("shoal-run.h5")).N, 40);
  r = shoal("analyze shoal-run.h5 --config both.toml");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, "");
  std::ifstream json(path("shoal-run.summary.json"));
  std::stringstream summary;
  summary << json.rdbuf();
  EXPECT_NE(summary.str().find("\"frames_analysed\": 3"), std::string::npos) << summary.str();  // 0, 0.1, 0.2 of 5 frames
  EXPECT_NE(summary.str().find("\"clusters\": false"), std::string::npos) << summary.str();
  // Each command checks the other's table too, and names it.
  std::ofstream(path("bad.toml")) << "N = 40\n[analyze]\nevry = 2\n";
  r = shoal("run --config bad.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "shoal: error: unknown key 'evry' in [analyze] of config file 'bad.toml'; did "
                      "you mean 'every'?\n");
}

}  // namespace
