// `shoal run`'s bad input and its command line as a user meets it: every refusal names the
// problem and exits 2 with no file; help, ranges, config files, unknown options.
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

namespace fs = std::filesystem;

namespace {

using shoal::test::Cli;
using shoal::test::Result;
using shoal::test::ring;
using shoal::test::ring_y;
using shoal::test::shoal_executable;
using shoal::test::write_minimal_init;

struct BadInput {
  std::string args, message;
};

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
