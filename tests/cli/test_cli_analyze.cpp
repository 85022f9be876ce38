// `shoal analyze` end to end: hand-made trajectories with exact answers, a short simulated run,
// a run cut short or interrupted, the summary's keys, and every bad input.
#include "analyze_fixture.hpp"

namespace fs = std::filesystem;

namespace {

using shoal::test::Analyze;
using shoal::test::lattice;
using shoal::test::write_trajectory;
using shoal::test::Result;

TEST_F(Analyze, hand_made_frames_give_their_exact_measures) {
  const double a = 1.5;
  std::vector<shoal::HostState> frames = {lattice(10, a, 0.3, 0.0, 0), lattice(10, a, 0.3, 0.1, 1)};
  for (std::size_t i = 0; i < 50; ++i) frames[1].theta[i] = 0.3 + M_PI / 2;  // half turned by 90°
  write_trajectory(path("hand.h5"), frames, 0.1);
  const Result r = shoal("analyze hand.h5 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;

  // Tolerances: the round-off of 100-term sums.
  const std::vector<double> p = read("hand.analysis.h5", "/series/polarization");
  EXPECT_NEAR(p[0], 1.0, 1e-14);
  EXPECT_NEAR(p[1], std::sqrt(0.5), 1e-14);
  const std::vector<double> vx = read("hand.analysis.h5", "/series/mean_velocity_x"),
                            vy = read("hand.analysis.h5", "/series/mean_velocity_y");
  EXPECT_NEAR(vx[0], std::cos(0.3), 1e-14);
  EXPECT_NEAR(vy[0], std::sin(0.3), 1e-14);
  EXPECT_NEAR(vx[1], 0.5 * (std::cos(0.3) - std::sin(0.3)), 1e-14);
  EXPECT_NEAR(vy[1], 0.5 * (std::sin(0.3) + std::cos(0.3)), 1e-14);
  const std::vector<double> cos_angle = read("hand.analysis.h5", "/series/cos_orientation");
  EXPECT_NEAR(cos_angle[0], std::cos(0.3), 1e-14);
  EXPECT_NEAR(read("hand.analysis.h5", "/series/group_length")[0], 9 * a * std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(read("hand.analysis.h5", "/series/nnd")[0], a);
  EXPECT_DOUBLE_EQ(read("hand.analysis.h5", "/series/vnd")[0], a);
  EXPECT_NEAR(read("hand.analysis.h5", "/series/density")[0], 100 / (81 * a * a), 1e-12);

  const nlohmann::json s = summary("hand.summary.json");
  EXPECT_EQ(s["frames_analysed"], 2);
  EXPECT_EQ(s["run_complete"], true);
  EXPECT_NEAR(s["nnd_mean"].get<double>(), a, 1e-14);
  EXPECT_NEAR(s["vnd_mean"].get<double>(), a, 1e-14);
  // One cluster: a uniform lattice has no density contrast to split it.
  EXPECT_EQ(read("hand.analysis.h5", "/series/cluster_count")[0], 1.0);
}

TEST_F(Analyze, a_simulated_run_end_to_end) {
  ASSERT_EQ(shoal("run --N 300 --T 4 --save-every 10 --seed 3 --quiet").status, 0);
  const std::string before = bytes("shoal-run.h5");
  const Result r = shoal("analyze shoal-run.h5 --every 2 --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(bytes("shoal-run.h5"), before) << "the input must not change";
  const nlohmann::json s = summary("shoal-run.summary.json");
  for (const char* key : {"polarization_mean_last80", "polarization_std_last80",
                          "dominant_frequency_dPdt", "clusters_mean", "nnd_mean", "vnd_mean",
                          "xi_vs_L_slope", "xi_vs_L_intercept", "xi_vs_L_r2"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_EQ(s["frames_analysed"], 21);  // frames at t = 0, 0.2, ..., 4
  // The series agree with the trajectory's own polarization (every other frame).
  std::vector<double> p_run;
  {
    const hid_t f = H5Fopen(path("shoal-run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "/frames/polarization", H5P_DEFAULT);
    p_run.resize(41);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, p_run.data());
    H5Dclose(d);
    H5Fclose(f);
  }
  const std::vector<double> p = read("shoal-run.analysis.h5", "/series/polarization");
  ASSERT_EQ(p.size(), 21u);
  for (std::size_t k = 0; k < p.size(); ++k) EXPECT_NEAR(p[k], p_run[2 * k], 1e-12) << k;
  // Labels: one row per analysed frame, one column per fish, clusters numbered from 0.
  const std::vector<double> labels = read("shoal-run.analysis.h5", "/clusters/labels");
  EXPECT_EQ(labels.size(), 21u * 300u);
  // The window options select frames by time.
  ASSERT_EQ(shoal("analyze shoal-run.h5 --from 1 --to 2 --out w.h5 --json w.json --quiet").status, 0);
  const std::vector<double> t = read("w.h5", "/frames/time");
  ASSERT_EQ(t.size(), 11u);
  EXPECT_NEAR(t.front(), 1.0, 1e-12);
  EXPECT_NEAR(t.back(), 2.0, 1e-12);
}

TEST_F(Analyze, the_mean_velocity_sums_the_flow_as_the_run_did) {
  // A jittered lattice of 3,600 fish (no pair closer than 0.4, so |U| stays below 0.1) whose file
  // says the FMM summed its flow, and the same frame saying the direct sum: each mean velocity
  // must equal a brute-force <p + U> (the paper's real formula) to 2e-11: the FMM's tolerance
  // 1e-10 times max |U| < 0.1 bounds each fish's error and so the mean's; the mean flow itself is
  // far larger (checked > 1e-6).
  const int m = 60;
  const double I_f = 0.05;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), heading(-M_PI, M_PI);
  shoal::HostState s;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i) {
      s.x.push_back(i + jitter(rng));
      s.y.push_back(j + jitter(rng));
      s.theta.push_back(0.5 + 0.3 * heading(rng));
    }
  const std::size_t n = s.size();
  double vx = 0, vy = 0, ux = 0, uy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double u = 0, v = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == i) continue;
      const double dx = s.x[i] - s.x[k], dy = s.y[i] - s.y[k], r2 = dx * dx + dy * dy;
      const double a = std::atan2(dy, dx) - s.theta[k];
      const double pkx = std::cos(s.theta[k]), pky = std::sin(s.theta[k]);
      u += I_f / M_PI * (-pky * std::sin(2 * a) + pkx * std::cos(2 * a)) / r2;
      v += I_f / M_PI * (pkx * std::sin(2 * a) + pky * std::cos(2 * a)) / r2;
    }
    vx += std::cos(s.theta[i]) + u;
    vy += std::sin(s.theta[i]) + v;
    ux += u;
    uy += v;
  }
  vx /= double(n);
  vy /= double(n);
  ASSERT_GT(std::hypot(ux, uy) / double(n), 1e-6) << "the flow must matter to <v>";
  for (const char* flow : {"fmm", "direct"}) {
    SCOPED_TRACE(flow);
    shoal::RunInfo info;
    info.N = std::int64_t(n);
    info.params.I_f = I_f;
    info.T = 0;
    info.flow = flow;
    info.flow_tol = 1e-10;
    shoal::create_trajectory(path("lattice.h5"), info, s, 0.0, true);
    const Result r = shoal("analyze lattice.h5 --no-clusters --no-correlation --overwrite --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NEAR(read("lattice.analysis.h5", "/series/mean_velocity_x")[0], vx, 2e-11);
    EXPECT_NEAR(read("lattice.analysis.h5", "/series/mean_velocity_y")[0], vy, 2e-11);
  }
}

TEST_F(Analyze, the_mean_velocity_has_the_runs_short_distance_switch) {
  // Four fish at distances exact in binary, nearest neighbours d = 1/16, 1/8, 1/4, 1/16; the file
  // says H = 1/8: <v> = <p + f U>, f_i = 1 / (1 + exp(10 (H - d_i) / H)), U by std::complex.
  shoal::HostState s;
  s.x = {0.0, 0.125, 0.0, -0.0625};
  s.y = {0.0, 0.0, 0.25, 0.0};
  s.theta = {0.3, -1.1, 2.0, 0.7};
  const double I_f = 0.01, H = 0.125, d[] = {0.0625, 0.125, 0.25, 0.0625};
  double vx = 0, vy = 0, vx_off = 0;
  for (int i = 0; i < 4; ++i) {
    std::complex<double> w = 0;
    for (int k = 0; k < 4; ++k) {
      if (k == i) continue;
      const std::complex<double> dz(s.x[i] - s.x[k], s.y[i] - s.y[k]);
      w += I_f / M_PI * std::polar(1.0, s.theta[k]) / (dz * dz);
    }
    const double f = 1.0 / (1.0 + std::exp(10.0 * (H - d[i]) / H));
    vx += (std::cos(s.theta[i]) + f * w.real()) / 4;
    vy += (std::sin(s.theta[i]) - f * w.imag()) / 4;
    vx_off += (std::cos(s.theta[i]) + w.real()) / 4;
  }
  ASSERT_GT(std::abs(vx - vx_off), 0.01) << "the switch must matter to <v>";
  shoal::RunInfo info;
  info.N = 4;
  info.params.I_f = I_f;
  info.params.flow_switch_distance = H;
  info.T = 0;
  info.flow = "direct";
  info.flow_tol = 1e-10;
  shoal::create_trajectory(path("switch.h5"), info, s, 0.0, true);
  const Result r = shoal("analyze switch.h5 --no-clusters --no-correlation --quiet");
  ASSERT_EQ(r.status, 0) << r.output;
  // Relative 1e-12 of the flow (|U| < 2 here): sums of four terms.
  EXPECT_NEAR(read("switch.analysis.h5", "/series/mean_velocity_x")[0], vx, 1e-12);
  EXPECT_NEAR(read("switch.analysis.h5", "/series/mean_velocity_y")[0], vy, 1e-12);
}

TEST_F(Analyze, a_run_cut_short_is_analysed_to_its_last_frame_and_says_so) {
  // A file whose last frame is short of its T: a run killed, or one still being written, which
  // looks the same; the message and the summary say both.
  write_trajectory(path("short.h5"),
                   {lattice(6, 1.0, 0.0, 0.0, 0), lattice(6, 1.0, 0.1, 0.1, 1),
                    lattice(6, 1.0, 0.2, 0.2, 2)},
                   5.0);
  Result r = shoal("analyze short.h5 --quiet --no-correlation");
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json s = summary("short.summary.json");
  EXPECT_EQ(s["run_complete"], false);
  EXPECT_EQ(s["run_status"], "incomplete (still running, or killed)");
  EXPECT_NEAR(s["last_complete_frame_time"].get<double>(), 0.2, 1e-12);
  EXPECT_EQ(s["frames_analysed"], 3);
  r = shoal("analyze short.h5 --no-correlation --overwrite");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("incomplete (still running, or killed)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("cut short"), std::string::npos) << r.output;
  EXPECT_EQ(summary("short.summary.json")["run_status"], "incomplete (still running, or killed)");
}

TEST_F(Analyze, an_interrupted_analysis_removes_its_temporary_and_says_nothing_was_written) {
  // 51 frames of 2,000 fish, everything: about two seconds of work on a quiet machine, to stop
  // with SIGINT (Ctrl-C) and SIGTERM once the analysis is under way. Under way means its
  // temporary output exists (shoal listens for signals before it creates that file), so the test
  // does not depend on how fast the analysis is: a fixed delay went stale when C(r) got faster.
  ASSERT_EQ(shoal("run --N 2000 --T 5 --save-every 10 --quiet --out big.h5").status, 0);
  const auto temporary_exists = [&] {
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().filename().string().rfind("big.analysis.h5.tmp-", 0) == 0) return true;
    return false;
  };
  for (const int signal : {SIGINT, SIGTERM}) {
    bool stopped = false;
    for (int attempt = 0; attempt < 3 && !stopped; ++attempt) {
      const pid_t child = fork();
      ASSERT_GE(child, 0);
      if (child == 0) {
        const std::string cmd = "cd '" + dir_.string() + "' && OMP_PROC_BIND=false exec " +
                                shoal::test::shoal_executable() + " analyze big.h5 > log 2>&1";
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
      }
      int status = 0;
      bool exited = false;
      for (int waited_ms = 0; waited_ms < 60000 && !temporary_exists(); waited_ms += 2) {
        if (waitpid(child, &status, WNOHANG) == child) {
          exited = true;
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      if (!exited) {
        kill(child, signal);
        waitpid(child, &status, 0);
      }
      ASSERT_TRUE(WIFEXITED(status)) << "the analysis did not exit by itself: " << bytes("log");
      if (WEXITSTATUS(status) == 0) {  // done before the signal came: a very fast machine
        fs::remove(path("big.analysis.h5"));
        fs::remove(path("big.summary.json"));
        continue;
      }
      EXPECT_EQ(WEXITSTATUS(status), 128 + signal);
      const std::string log = bytes("log");
      EXPECT_NE(log.find(signal == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
                std::string::npos)
          << log;
      EXPECT_NE(log.find("nothing was written"), std::string::npos) << log;
      for (const auto& entry : fs::directory_iterator(dir_)) {
        const std::string name = entry.path().filename().string();
        EXPECT_TRUE(name == "big.h5" || name == "big.xdmf" || name == "big.xdmf2" || name == "log" ||
                    name == "output.log")
            << "left behind: " << name;
      }
      stopped = true;
    }
    EXPECT_TRUE(stopped) << "signal " << signal << " never reached a running analysis";
  }
}

TEST_F(Analyze, a_hull_of_one_fish_has_no_density) {
  // N = 1 gave density_mean 1.7e18 (a hull area of round-off); now null, as N = 2 gives.
  for (const int n : {1, 2}) {
    const std::string name = "n" + std::to_string(n);
    ASSERT_EQ(shoal("run --N " + std::to_string(n) + " --T 0.2 --save-every 5 --quiet --out " +
                    name + ".h5").status, 0);
    const Result r = shoal("analyze " + name + ".h5 --quiet");
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json s = summary(name + ".summary.json");
    EXPECT_TRUE(s["density_mean"].is_null()) << n << ": " << s["density_mean"];
    for (const double area : read(name + ".analysis.h5", "/series/hull_area"))
      EXPECT_TRUE(std::isnan(area)) << n << ": " << area;
  }
}

/// A school of 2 x 50 fish on a fixed lattice (no flow, so v = p) whose halves head at +-phi(t),
/// so that P(t) = cos phi(t) = p(t): frames every `spacing` in time, steps of 0.1.
std::vector<shoal::HostState> school_with_polarization(const std::vector<double>& p,
                                                       double spacing) {
  std::vector<shoal::HostState> frames;
  for (std::size_t k = 0; k < p.size(); ++k) {
    shoal::HostState s = lattice(10, 1.0, 0.0, double(k) * spacing,
                                 std::int64_t(std::llround(double(k) * spacing / 0.1)));
    const double phi = std::acos(p[k]);
    for (std::size_t i = 0; i < s.size(); ++i) s.theta[i] = i % 2 == 0 ? phi : -phi;
    frames.push_back(s);
  }
  return frames;
}

TEST_F(Analyze, splitting_merging_time_is_a_period_shorter_than_the_span_or_null) {
  // P rises and oscillates with a period of 4 over a span of 20.5 (41 frames 0.5 apart): the
  // time is 4, within the spectrum's resolution (f = 0.25 +- 1/20.5); it used to be the span.
  std::mt19937_64 gen(2);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<double> periodic, drifting = {0.4};
  for (int k = 0; k < 41; ++k) {
    const double t = 0.5 * k;
    periodic.push_back(0.4 + 0.01 * t + 0.1 * std::sin(2 * M_PI * t / 4.0) + noise(gen));
    if (k > 0) drifting.push_back(drifting.back() + 0.01 + 3 * noise(gen));  // a biased walk
  }
  write_trajectory(path("periodic.h5"), school_with_polarization(periodic, 0.5), 20.0);
  write_trajectory(path("drifting.h5"), school_with_polarization(drifting, 0.5), 20.0);
  ASSERT_EQ(shoal("analyze periodic.h5 --quiet --no-correlation --no-clusters").status, 0);
  ASSERT_EQ(shoal("analyze drifting.h5 --quiet --no-correlation --no-clusters").status, 0);
  const nlohmann::json p = summary("periodic.summary.json");
  ASSERT_TRUE(p["splitting_merging_time"].is_number()) << p["splitting_merging_time_reason"];
  const double f = 1.0 / p["splitting_merging_time"].get<double>();
  EXPECT_NEAR(f, 0.25, 1.0 / 20.5);
  EXPECT_NEAR(p["dominant_frequency_dPdt"].get<double>(), f, 1e-12);
  EXPECT_LT(p["dominant_frequency_dPdt_p_value"].get<double>(), 0.05);
  EXPECT_TRUE(p["splitting_merging_time_reason"].is_null());
  EXPECT_EQ(p["frames_in_spectrum"], 41);
  // A drift with noise and no period: no time, and the reason.
  const nlohmann::json d = summary("drifting.summary.json");
  EXPECT_TRUE(d["splitting_merging_time"].is_null()) << d["splitting_merging_time"];
  EXPECT_TRUE(d["dominant_frequency_dPdt"].is_null());
  ASSERT_TRUE(d["splitting_merging_time_reason"].is_string());
  EXPECT_FALSE(d["splitting_merging_time_reason"].get<std::string>().empty());
}

TEST_F(Analyze, the_summary_keeps_every_key_null_where_not_computed_and_the_formats_page_names_them) {
  write_trajectory(path("run.h5"),
                   {lattice(6, 1.0, 0.0, 0.0, 0), lattice(6, 1.0, 0.1, 0.1, 1),
                    lattice(6, 1.0, 0.2, 0.2, 2)},
                   0.2);
  ASSERT_EQ(shoal("analyze run.h5 --quiet").status, 0);
  ASSERT_EQ(shoal("analyze run.h5 --quiet --no-clusters --no-correlation --out off.h5 "
                  "--json off.json").status, 0);
  const nlohmann::json all = summary("run.summary.json"), off = summary("off.json");
  std::vector<std::string> keys, option_keys;
  for (const auto& [key, value] : all.items()) keys.push_back(key);
  for (const auto& [key, value] : all["options"].items()) option_keys.push_back(key);
  // The same keys whatever is switched off.
  for (const std::string& key : keys) EXPECT_TRUE(off.contains(key)) << key;
  EXPECT_EQ(all.size(), off.size());
  for (const char* key : {"clusters_mean", "xi_mean", "xi_speed_mean", "xi_vs_L_slope",
                          "xi_vs_L_intercept", "xi_vs_L_r2", "xi_vs_L_points",
                          "information_speed", "information_speed_r2", "turn_fish"})
    EXPECT_TRUE(off[key].is_null()) << key << " = " << off[key];
  EXPECT_FALSE(all["clusters_mean"].is_null());
  // Options left unset are null, not -1 or an infinity.
  for (const char* key : {"from", "to", "turn_cluster", "turn_max_lag", "turn_from", "turn_to"})
    EXPECT_TRUE(all["options"][key].is_null()) << key << " = " << all["options"][key];
  // Every key, and every option, appears on the formats page, in backquotes (not in the GPU bundle,
  // which runs a shoal moved elsewhere, named by SHOAL_EXECUTABLE, without the sources).
  if (std::getenv("SHOAL_EXECUTABLE") != nullptr) return;
  std::ifstream in(shoal::test::source_file("docs/reference/formats.md"));
  std::stringstream page;
  page << in.rdbuf();
  ASSERT_GT(page.str().size(), 1000u);
  for (const std::string& key : keys)
    EXPECT_NE(page.str().find("`" + key + "`"), std::string::npos) << key;
  for (const std::string& key : option_keys)
    EXPECT_NE(page.str().find("`" + key + "`"), std::string::npos) << "options: " << key;
}

TEST_F(Analyze, notebooks_read_str_attributes_and_every_dataset_has_units_and_a_description) {
  // As h5py reads them (Debian's python3-h5py, installed by scripts/setup.sh): the analysis
  // file's string attributes came back as bytes and the trajectory's as str.
  if (std::getenv("SHOAL_EXECUTABLE") != nullptr)
    GTEST_SKIP() << "the GPU bundle (SHOAL_EXECUTABLE) carries no Python";
  ASSERT_EQ(shoal("run --N 60 --T 0.4 --save-every 10 --quiet --out run.h5").status, 0);
  const std::string t0 = "0:0.4";
  ASSERT_EQ(shoal("analyze run.h5 --quiet --turn " + t0).status, 0);
  const std::string script = shoal::test::source_file("tests/support/h5py_attributes.py");
  const std::string cmd = "/usr/bin/python3 '" + script + "' '" + path("run.h5") + "' '" +
                          path("run.analysis.h5") + "' 2>&1";
  std::string output;
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  EXPECT_EQ(status, 0) << output;
  const nlohmann::json s = summary("run.summary.json");
  EXPECT_EQ(s["run_status"], "complete");
}

TEST_F(Analyze, strays_far_out_do_not_stretch_c_of_r_and_leave_its_nearer_bins_as_they_were) {
  // 400 fish on a lattice of spacing 1 with random headings, and a pair of them flung 10^4 away
  // (as a close encounter does): C(r) stops at twice 3 times the reach of the rest from their
  // median, 6 x 13.12 (not at 10^4, 20,000 bins of 0.5), and its bins are those of C(r) over every
  // pair (summed here by brute force: equal to round-off).
  shoal::HostState s = lattice(20, 1.0, 0.0, 0.0, 0);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  for (double& theta : s.theta) theta = angle(random);
  s.x[0] = 1e4;
  s.y[0] = 0.0;
  s.x[1] = 1e4 + 0.05;
  s.y[1] = 0.0;
  shoal::HostState later = s;
  later.time = 0.1;
  later.step = 1;
  write_trajectory(path("stray.h5"), {s, later}, 0.1);
  const Result r = shoal("analyze stray.h5 --quiet --no-clusters");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::vector<double> c = read("stray.analysis.h5", "/correlation/velocity");
  const std::size_t bins = read("stray.analysis.h5", "/correlation/r").size();
  // The reach: the distance from the median (10, 9.5: two fish of the columns x = 0 and 1 left)
  // that holds all but 4 of the 400 fish, sqrt(10^2 + 8.5^2) (the fish at (0, 1) and (0, 18));
  // the bins out to 6 times it and one bin more.
  EXPECT_EQ(bins, std::size_t(std::ceil((6 * std::hypot(10.0, 8.5) + 0.5) / 0.5)));

  const std::size_t n = s.size();
  std::vector<double> vx(n), vy(n);
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += std::cos(s.theta[i]) / double(n);
    my += std::sin(s.theta[i]) / double(n);
  }
  double c0 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] = std::cos(s.theta[i]) - mx;
    vy[i] = std::sin(s.theta[i]) - my;
    c0 += (vx[i] * vx[i] + vy[i] * vy[i]) / double(n);
  }
  std::vector<double> sum(bins, 0.0), pairs(bins, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const std::size_t b = std::size_t(std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) / 0.5);
      if (b >= bins) continue;
      sum[b] += vx[i] * vx[j] + vy[i] * vy[j];
      pairs[b] += 1;
    }
  ASSERT_GT(pairs[0], 0.0);  // the stray pair, 0.05 apart
  for (std::size_t b = 0; b < bins; ++b) {
    if (pairs[b] == 0) {
      EXPECT_TRUE(std::isnan(c[b])) << "bin " << b;
    } else {
      EXPECT_NEAR(c[b], sum[b] / pairs[b] / c0, 1e-12) << "bin " << b;
    }
  }
}

TEST_F(Analyze, bad_input_is_refused_with_status_2_and_no_output) {
  std::ofstream(path("text.h5")) << "not hdf5\n";
  H5Fclose(H5Fcreate(path("foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  write_trajectory(path("run.h5"),
                   {lattice(6, 1.0, 0.0, 0.0, 0), lattice(6, 1.0, 0.1, 0.1, 1),
                    lattice(6, 1.0, 0.2, 0.2, 2)},
                   0.2);
  // A frame no school makes (a damaged file): one fish 10^20 away would take 10^20 bins of C(r).
  shoal::HostState far = lattice(6, 1.0, 0.1, 0.1, 1);
  far.x[0] = 1e20;
  write_trajectory(path("far.h5"), {lattice(6, 1.0, 0.0, 0.0, 0), far}, 0.1);
  std::ofstream(path("taken.json")) << "{}";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"analyze missing.h5", "missing.h5"},
      {"analyze text.h5", "not an HDF5 file"},
      {"analyze foreign.h5", "not a shoal trajectory"},
      {"analyze run.h5 --from 0.2 --to 0.1", "--from"},
      {"analyze run.h5 --from 3", "past the run's end"},
      {"analyze run.h5 --from 0.15 --to 0.18", "no complete frame"},
      {"analyze run.h5 --every 0", "--every"},
      {"analyze run.h5 --min-cluster-size 1", "--min-cluster-size"},
      {"analyze run.h5 --min-samples -1", "--min-samples"},
      {"analyze run.h5 --corr-bin-width 0", "--corr-bin-width"},
      {"analyze run.h5 --turn 0:0.2 --turn-max-lag 0", "--turn-max-lag"},
      {"analyze run.h5 --turn 0:0.2 --turn-max-lag -1", "--turn-max-lag"},
      {"analyze run.h5 --turn 0:0.2 --turn-max-lag 0.01", "--turn-max-lag"},
      {"analyze run.h5 --bogus", "--bogus"},
      {"analyze run.h5 --every two", "--every"},
      {"analyze", "no trajectory given"},
      {"analyze run.h5 --json taken.json", "--overwrite"},
      {"analyze far.h5", "frame 1 of 'far.h5': a group of 36 fish spans 1e+20, more than 10^6 bins"},
  };
  for (const Case& c : cases) {
    const Result r = shoal(c.args + " --out new.h5");
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(path("new.h5"))) << c.args;
    EXPECT_FALSE(fs::exists(path("run.summary.json"))) << c.args;
  }
  EXPECT_EQ(bytes("taken.json"), "{}");
  // An existing analysis is kept unless --overwrite.
  ASSERT_EQ(shoal("analyze run.h5 --quiet").status, 0);
  const std::string first = bytes("run.summary.json");
  EXPECT_EQ(shoal("analyze run.h5 --quiet").status, 2);
  EXPECT_EQ(shoal("analyze run.h5 --quiet --overwrite --every 2").status, 0);
  EXPECT_NE(bytes("run.summary.json"), first);
}

}  // namespace
