// `shoal run` end to end: help and version, a run and its file, bit-identical results across
// thread counts, backends and methods, the initial conditions, progress and the final line.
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

#include "shoal/io/trajectory.hpp"
#include "shoal/run/init_seed.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Cli;
using shoal::test::Result;
using shoal::test::ring;
using shoal::test::ring_y;
using shoal::test::shoal_executable;
using shoal::test::write_minimal_init;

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
  // N = 2000, 100 steps: the FMM at 1e-10 against the direct sum, to 1e-8 in every position;
  // the config file's keys are the flags' names; fmm is bit-identical across thread counts like
  // the rest.
  const std::string args = " --N 2000 --T 1 --save-every 100 --seed 4 --quiet";
  ASSERT_EQ(shoal("run --out direct.h5 --flow direct" + args).status, 0);
  ASSERT_EQ(shoal("run --out fmm.h5 --flow fmm --flow-tol 1e-10" + args, "OMP_NUM_THREADS=2").status, 0);
  std::ofstream(path("fmm.toml")) << "flow = \"fmm\"\nflow-tol = 1e-10\n";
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

}  // namespace
