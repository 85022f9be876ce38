// A slice of the paper's reproduction (docs/PAPER.md), run as a user would run it (`shoal run`,
// then `shoal analyze`) and checked against the paper's values (shared/paper/massive-schools.tex).
// The tolerances come from shoal's spread over seeds, stated beside each check; the full
// comparison, with every seed, is docs/PAPER.md and its studies (studies/paper-*.toml).
// ctest label `paper`: about two minutes on one core.
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace {

class Paper : public shoal::test::CliFixture {
 protected:
  /// `shoal run` then `shoal analyze` of one school; the analysis' JSON summary.
  nlohmann::json run_and_analyze(const std::string& name, const std::string& run_args,
                                 const std::string& analyze_args) {
    const auto run = shoal("run " + run_args + " --out " + name + ".h5 --quiet", "OMP_NUM_THREADS=1");
    EXPECT_EQ(run.status, 0) << run.output;
    const auto analyze =
        shoal("analyze " + name + ".h5 --quiet " + analyze_args, "OMP_NUM_THREADS=1");
    EXPECT_EQ(analyze.status, 0) << analyze.output;
    std::ifstream in(path(name + ".summary.json"));
    return nlohmann::json::parse(in);
  }
};

// Table S1: P = 0.96 at N = 100 with the paper's parameters (I_a = 9, I_n = 0.5, I_f = 0.01),
// and P rising as I_a/I_n grows (Fig. S8C: 1/(1 - P) = 1.23 I_a/I_n + 3.23, so P = 0.975 at
// I_a/I_n = 30). shoal over seeds 1-9 at (9, 0.5): P = 0.9622 +- 0.0010 (sd); at (9, 0.3),
// seeds 1-2: 0.973, 0.974. The tolerances (0.01) are ten times shoal's spread between seeds.
// Fig. 3D: xi = 0.37 L - 0.84 over polarized schools. At N = 100, seeds 1-9: L = 9.08 +- 0.54,
// xi = 2.36 +- 0.06, xi off the line by -0.16 +- 0.20. One seed's L is at the mercy of a
// straggler (seed 2 alone: L = 10.1, 0.62 off), so the check takes the mean of three seeds
// (sd of that mean about 0.12); the tolerance, 0.6, is a quarter of the line's value.
TEST_F(Paper, polarization_and_correlation_length_of_100_fish) {
  double p = 0, L = 0, xi = 0;
  const int seeds = 3;
  for (int seed = 1; seed <= seeds; ++seed) {
    const nlohmann::json a =
        run_and_analyze("ia9_in0.5_s" + std::to_string(seed),
                        "--N 100 --T 1000 --seed " + std::to_string(seed),
                        "--from 200 --every 5 --no-clusters");
    p += double(a["polarization_mean_last80"]) / seeds;
    L += double(a["group_length_mean"]) / seeds;
    xi += double(a["xi_mean"]) / seeds;
  }
  EXPECT_NEAR(p, 0.96, 0.01) << "Table S1, N = 100";
  EXPECT_NEAR(xi, 0.37 * L - 0.84, 0.6) << "Fig. 3D at L = " << L;

  const nlohmann::json b = run_and_analyze("ia9_in0.3", "--N 100 --T 1000 --seed 2 --In 0.3",
                                           "--from 200 --no-clusters --no-correlation");
  const double q = b["polarization_mean_last80"];
  EXPECT_NEAR(q, 1.0 - 1.0 / (1.23 * 9.0 / 0.3 + 3.23), 0.01) << "Fig. S8C's fit at I_a/I_n = 30";
  EXPECT_GT(q, p) << "less noise, more order";
}

// Fig. 2B and F: a school of 1,000 fish swims as one cohesive school ("behaving mostly as an
// indivisible entity"). shoal, seed 1, from t = 200 to 300: one HDBSCAN cluster in every frame
// (1.04 over the 28 frames every 5 from t = 200 to 335; the fish it leaves out are stragglers
// and the school's thin edge). The check allows one frame in four with a second cluster.
TEST_F(Paper, a_school_of_1000_fish_is_one_cluster) {
  const nlohmann::json a = run_and_analyze("n1000", "--N 1000 --T 300 --seed 1",
                                           "--from 200 --every 10 --no-correlation");
  const double clusters = a["clusters_mean"];
  EXPECT_GE(clusters, 1.0);
  EXPECT_LE(clusters, 1.25) << "Fig. 2F, N = 1000";
}

}  // namespace
