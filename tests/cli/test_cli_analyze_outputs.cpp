// `shoal analyze`'s outputs: what the analysis records of its run, its summary's name, a turn's
// information speed, an output claimed against a second analysis, and the correlations where they
// mean nothing (no flow, too few fish) or a school sits at the single-cluster boundary.
#include "analyze_fixture.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Analyze;
using shoal::test::lattice;
using shoal::test::write_trajectory;
using shoal::test::Result;
using shoal::test::string_attribute;  // of a file's object by name (hdf5_attributes.hpp)
using shoal::test::attribute_names;

std::string string_attribute(hid_t object, const char* name) {
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  if (a < 0) return "(none)";
  const hid_t type = H5Aget_type(a);
  char* text = nullptr;
  H5Aread(a, type, &text);
  std::string value = text ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(a);
  return value;
}

double double_attribute(hid_t object, const char* name) {
  double value = std::nan("");
  const hid_t a = H5Aopen(object, name, H5P_DEFAULT);
  if (a < 0) return value;
  H5Aread(a, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(a);
  return value;
}

TEST_F(Analyze, a_second_analysis_with_another_out_writes_its_own_summary_beside_it) {
  // --out names the analysis, and its summary follows it: two analyses of one run, with other
  // options, no longer both claim RUN.summary.json.
  ASSERT_EQ(shoal("run --N 40 --T 0.2 --save-every 10 --quiet --out r.h5").status, 0);
  Result r = shoal("analyze r.h5 --out a.analysis.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  r = shoal("analyze r.h5 --out b.h5 --min-cluster-size 3 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(path("a.summary.json")));
  EXPECT_TRUE(fs::exists(path("b.summary.json")));
  EXPECT_FALSE(fs::exists(path("r.summary.json")));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(path("b.summary.json")))["analysis_file"], "b.h5");
  // Without --out, beside the run as always; --json still wins.
  ASSERT_EQ(shoal("analyze r.h5 --quiet").status, 0);
  EXPECT_TRUE(fs::exists(path("r.summary.json")));
  ASSERT_EQ(shoal("analyze r.h5 --out c.h5 --json elsewhere.json --quiet").status, 0);
  EXPECT_TRUE(fs::exists(path("elsewhere.json")));
  EXPECT_FALSE(fs::exists(path("c.summary.json")));
}

TEST_F(Analyze, the_analysis_records_the_run_parameters_and_where_the_run_was) {
  // Analysed from the parent folder, as `shoal analyze runs/a.h5`: the file must name the run
  // by an absolute path too, and carry the run's attributes, so that it reads from anywhere.
  fs::create_directories(path("runs"));
  ASSERT_EQ(shoal("run --N 40 --T 0.2 --save-every 10 --seed 5 --Ia 4 --In 0.3 --quiet "
                  "--out runs/a.h5").status, 0);
  ASSERT_EQ(shoal("analyze runs/a.h5 --quiet").status, 0);
  const hid_t run = H5Fopen(path("runs/a.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t analysis = H5Fopen(path("runs/a.analysis.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(run, 0);
  ASSERT_GE(analysis, 0);
  EXPECT_EQ(string_attribute(analysis, "source"), "runs/a.h5");  // as given, as before
  EXPECT_EQ(string_attribute(analysis, "source_absolute"),
            fs::absolute(path("runs/a.h5")).lexically_normal().string());
  ASSERT_GT(H5Lexists(analysis, "/run", H5P_DEFAULT), 0) << "no /run group";
  const hid_t group = H5Gopen2(analysis, "/run", H5P_DEFAULT);
  ASSERT_GE(group, 0);
  // Every root attribute of the run, by name; the parameters with their values.
  EXPECT_EQ(attribute_names(group), attribute_names(run));
  EXPECT_EQ(double_attribute(group, "I_a"), 4.0);
  EXPECT_EQ(double_attribute(group, "I_n"), 0.3);
  EXPECT_EQ(double_attribute(group, "seed"), 5.0);
  EXPECT_EQ(string_attribute(group, "format"), "shoal-trajectory");
  H5Gclose(group);
  H5Fclose(analysis);
  H5Fclose(run);
}

TEST_F(Analyze, a_turn_gives_the_information_speed) {
  // The synthetic disc of 300 fish whose turn spreads from the centre at c = 2, as a trajectory.
  const double c = 2.0;
  const shoal::test::SyntheticTurn s = shoal::test::turning_disc(300, c, 7);
  const std::size_t m = s.t.size();
  std::vector<shoal::HostState> frames(m);
  for (std::size_t k = 0; k < m; ++k) {
    frames[k].time = s.t[k] - s.t[0];
    frames[k].step = std::int64_t(k);
    for (int i = 0; i < s.n; ++i) {
      frames[k].x.push_back(s.x[std::size_t(i) * m + k]);
      frames[k].y.push_back(s.y[std::size_t(i) * m + k]);
      frames[k].theta.push_back(0.0);
    }
  }
  write_trajectory(path("turn.h5"), frames, frames.back().time);
  const double end = frames.back().time;
  Result r = shoal("analyze turn.h5 --quiet --no-correlation --no-clusters --every 20 --turn 0:" +
                   std::to_string(end));
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = summary("turn.summary.json");
  EXPECT_NEAR(j["information_speed"].get<double>(), std::sqrt(M_PI) * c, 0.05 * std::sqrt(M_PI) * c);
  EXPECT_GT(j["information_speed_r2"].get<double>(), 0.98);
  EXPECT_EQ(read("turn.analysis.h5", "/turn/rank")[0], 1.0);  // the centre fish leads
  // Over a named set of fish: the first 100 (the disc's fish are in random order).
  r = shoal("analyze turn.h5 --quiet --no-correlation --no-clusters --out t2.h5 --json t2.json "
            "--turn-fish 0-99 --turn 0:" + std::to_string(end));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(read("t2.h5", "/turn/fish").size(), 100u);
  // A window of fewer than three frames, a malformed one, and set options without a window.
  for (const std::string& bad : {std::string("--turn 0:0.1"), std::string("--turn 5"),
                                 std::string("--turn-fish 0-9"), std::string("--turn-fish 9-0 --turn 0:5")}) {
    r = shoal("analyze turn.h5 --quiet --out bad.h5 --json bad.json " + bad);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("--turn"), std::string::npos) << bad << "\n" << r.output;
    EXPECT_FALSE(fs::exists(path("bad.h5"))) << bad;
  }
}

// ---- outputs claimed, and correlations where they mean nothing -----------------------------------

/// The dimensions of a dataset.
std::vector<hsize_t> dims_of(const std::string& file, const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<hsize_t> dims(std::size_t(std::max(H5Sget_simple_extent_ndims(space), 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  return dims;
}

TEST_F(Analyze, two_analyses_of_one_run_at_once_the_second_is_refused) {
  // The second is started while the first is known to be running: the first holds its output's
  // temporary and is stopped (SIGSTOP) until the second has answered, so no timing decides it.
  // Both used to exit 0 saying they wrote the files, and only one analysis survived.
  ASSERT_EQ(shoal("run --N 500 --T 2 --save-every 5 --quiet --out big.h5").status, 0);
  const auto temporary_exists = [&] {
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().filename().string().rfind("big.analysis.h5.tmp-", 0) == 0) return true;
    return false;
  };
  bool caught = false;
  for (int attempt = 0; attempt < 5 && !caught; ++attempt) {
    const pid_t first = fork();
    ASSERT_GE(first, 0);
    if (first == 0) {
      const std::string cmd = "cd '" + dir_.string() + "' && OMP_PROC_BIND=false exec " +
                              shoal::test::shoal_executable() + " analyze big.h5 > first.log 2>&1";
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    bool exited = false;
    while (!temporary_exists() && !exited) exited = waitpid(first, &status, WNOHANG) == first;
    if (exited) {  // done before it was seen running: a very fast machine
      fs::remove(path("big.analysis.h5"));
      fs::remove(path("big.summary.json"));
      continue;
    }
    ASSERT_EQ(kill(first, SIGSTOP), 0);
    const Result second = shoal("analyze big.h5 --every 2 --no-correlation");
    const Result forced = shoal("analyze big.h5 --every 2 --no-correlation --overwrite");
    kill(first, SIGCONT);
    ASSERT_EQ(waitpid(first, &status, 0), first);
    caught = true;
    ASSERT_TRUE(WIFEXITED(status)) << bytes("first.log");
    EXPECT_EQ(WEXITSTATUS(status), 0) << bytes("first.log");
    EXPECT_NE(bytes("first.log").find("wrote 'big.analysis.h5' and 'big.summary.json'"),
              std::string::npos) << bytes("first.log");
    for (const Result& r : {second, forced}) {
      EXPECT_EQ(r.status, 2) << r.output;
      EXPECT_NE(r.output.find("another process is writing it"), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("wrote"), std::string::npos) << r.output;
    }
  }
  ASSERT_TRUE(caught) << "the first analysis was never seen running";
  // The first's files survive whole.
  nlohmann::json s = summary("big.summary.json");
  EXPECT_EQ(s["options"]["every"], 1);
  EXPECT_EQ(s["frames_analysed"], 41);
  EXPECT_EQ(read("big.analysis.h5", "/frames/index").size(), 41u);
  // Once it has finished, the same refusal; --overwrite replaces a finished analysis.
  Result r = shoal("analyze big.h5 --every 2 --no-correlation");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("exists; pass --overwrite"), std::string::npos) << r.output;
  r = shoal("analyze big.h5 --every 2 --no-correlation --overwrite --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  s = summary("big.summary.json");
  EXPECT_EQ(s["options"]["every"], 2);
  EXPECT_EQ(read("big.analysis.h5", "/frames/index").size(), 21u);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
        << "left behind: " << entry.path().filename();
}

TEST_F(Analyze, without_flow_the_speed_correlation_is_nan_and_says_why) {
  // --If 0: every |v| = |p| = 1 to rounding (a deviation of about 1e-16), and C(r) of that
  // rounding reached 0.14. With flow the speed fluctuates (about 1e-3) and keeps its C(r).
  ASSERT_EQ(shoal("run --N 60 --If 0 --In 0 --T 1 --save-every 20 --quiet --out still.h5").status, 0);
  ASSERT_EQ(shoal("run --N 60 --T 1 --save-every 20 --quiet --out flow.h5").status, 0);
  for (const char* run : {"still", "flow"}) {
    const Result r = shoal(std::string("analyze ") + run + ".h5 --quiet --no-clusters");
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const std::vector<double> still = read("still.analysis.h5", "/correlation/speed");
  ASSERT_EQ(dims_of(path("still.analysis.h5"), "/correlation/speed").at(0), 6u);
  ASSERT_GT(still.size(), 6u);
  for (const double c : still) EXPECT_TRUE(std::isnan(c)) << c;
  for (const double xi : read("still.analysis.h5", "/series/xi_speed")) EXPECT_TRUE(std::isnan(xi));
  const std::string reason =
      string_attribute(path("still.analysis.h5"), "/correlation/speed", "undefined_reason");
  EXPECT_NE(reason.find("the speed does not fluctuate in 6 of 6 frames"), std::string::npos)
      << reason;
  EXPECT_NE(reason.find("rounding level"), std::string::npos) << reason;
  const nlohmann::json s = summary("still.summary.json");
  EXPECT_TRUE(s["xi_speed_mean"].is_null());
  EXPECT_EQ(s["xi_speed_reason"], reason);
  // The velocity's C(r) is data without flow: the headings fluctuate.
  std::size_t finite_velocity = 0;
  for (const double c : read("still.analysis.h5", "/correlation/velocity"))
    finite_velocity += std::isfinite(c) ? 1 : 0;
  EXPECT_GT(finite_velocity, 6u);

  std::size_t finite = 0;
  for (const double c : read("flow.analysis.h5", "/correlation/speed"))
    finite += std::isfinite(c) ? 1 : 0;
  EXPECT_GT(finite, 6u);
  EXPECT_EQ(string_attribute(path("flow.analysis.h5"), "/correlation/speed", "undefined_reason"),
            "(absent)");
  EXPECT_TRUE(summary("flow.summary.json")["xi_speed_reason"].is_null());
  EXPECT_FALSE(summary("flow.summary.json")["xi_speed_mean"].is_null());
}

TEST_F(Analyze, too_few_fish_give_a_correlation_row_per_frame_and_no_xi) {
  // N = 1: no pair, no bin, but one row per frame (F x 0; it was 0 x 0). N = 2: the one pair has
  // C = -1, and the interpolation from C(0) = 1 gave xi = 0.375 in every frame. N = 3: three
  // pairs, no average. A school of 100 keeps its xi.
  for (const int n : {1, 2, 3, 100}) {
    const std::string name = "n" + std::to_string(n);
    ASSERT_EQ(shoal("run --N " + std::to_string(n) + " --T 1 --save-every 20 --quiet --out " +
                    name + ".h5").status, 0);
    const Result r = shoal("analyze " + name + ".h5 --quiet --no-clusters");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string file = path(name + ".analysis.h5");
    const std::vector<double> xi = read(name + ".analysis.h5", "/series/xi");
    ASSERT_EQ(xi.size(), 6u) << n;
    const std::size_t bins = read(name + ".analysis.h5", "/correlation/r").size();
    for (const char* c : {"/correlation/velocity", "/correlation/speed"})
      EXPECT_EQ(dims_of(file, c), (std::vector<hsize_t>{6, bins})) << n << " " << c;
    const std::string reason = string_attribute(file, "/series/xi", "undefined_reason");
    const nlohmann::json s = summary(name + ".summary.json");
    if (n == 100) {
      for (const double x : xi) EXPECT_TRUE(std::isfinite(x) && x > 0) << x;
      EXPECT_EQ(reason, "(absent)");
      continue;
    }
    for (const double x : xi) EXPECT_TRUE(std::isnan(x)) << n << ": " << x;
    EXPECT_TRUE(s["xi_mean"].is_null()) << n;
    const std::string why = n == 1 ? "xi is NaN in 6 of 6 frames: no pair of fish"
                                   : "xi is NaN in 6 of 6 frames: a bin the zero crossing is "
                                     "interpolated from holds fewer than 10 pairs";
    EXPECT_EQ(reason.rfind(why, 0), 0u) << n << ": " << reason;
    if (n == 1) EXPECT_EQ(bins, 0u);
  }
}

TEST_F(Analyze, a_school_near_the_single_cluster_boundary_does_not_flip) {
  // Ten frames of one school, each a fresh draw of two discs of 500 fish 0.8 apart (two neighbour
  // spacings): the whole school's stability and its clusters' tie, and by the libraries' rule
  // (--single-cluster-margin 1) the count flipped from frame to frame, as a run from the disc
  // counted 1, 1, 1, 1, 44, 1, 10. By default every frame is one cluster.
  std::vector<shoal::HostState> frames;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    shoal::HostState s;
    for (int d = 0; d < 2; ++d)
      for (int i = 0; i < 500; ++i) {
        const double r = 5.0 * std::sqrt(u(g)), a = 2.0 * M_PI * u(g);
        s.x.push_back(r * std::cos(a) + (d == 1 ? 10.8 : 0.0));
        s.y.push_back(r * std::sin(a));
        s.theta.push_back(0.0);
      }
    s.time = 0.1 * (seed - 1);
    s.step = seed - 1;
    frames.push_back(s);
  }
  write_trajectory(path("edge.h5"), frames, frames.back().time);
  Result r = shoal("analyze edge.h5 --quiet --no-correlation");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const double c : read("edge.analysis.h5", "/series/cluster_count")) EXPECT_EQ(c, 1.0);
  EXPECT_EQ(summary("edge.summary.json")["options"]["single_cluster_margin"], 2.0);
  r = shoal("analyze edge.h5 --quiet --no-correlation --single-cluster-margin 1 --out l.h5 "
            "--json l.json");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<double> libraries = read("l.h5", "/series/cluster_count");
  EXPECT_NE(*std::min_element(libraries.begin(), libraries.end()),
            *std::max_element(libraries.begin(), libraries.end()))
      << "the construction no longer sits at the libraries' boundary";
  r = shoal("analyze edge.h5 --quiet --single-cluster-margin 0.5 --out m.h5 --json m.json");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--single-cluster-margin"), std::string::npos) << r.output;
}

}  // namespace
