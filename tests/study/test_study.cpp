// Studies: the study file's reader and the expansion of its grids, ranges and seeds into runs,
// against hand-written lists; every bad study file; Table S1's file and its count.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "cli_fixture.hpp"
#include "shoal/study/study.hpp"

namespace {

using namespace shoal::study;
using V = std::vector<Value>;
using Run = shoal::study::Run;

std::vector<shoal::study::Run> runs_of(const std::string& text) { return expand(parse_study(text, "s.toml")); }

std::string error_of(const std::string& text) {
  try {
    runs_of(text);
  } catch (const StudyError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(StudyRange, both_ends_included_and_exact_as_written) {
  EXPECT_EQ(parse_range("0.3:0.7:0.2", false), (V{0.3, 0.5, 0.7}));
  EXPECT_EQ(parse_range("0.1:0.3:0.1", false), (V{0.1, 0.2, 0.3}));  // not 0.30000000000000004
  EXPECT_EQ(parse_range("1e-3:3e-3:1e-3", false), (V{1e-3, 2e-3, 3e-3}));
  EXPECT_EQ(parse_range("5:5:1", true), (V{std::int64_t(5)}));
  const V sizes = parse_range("110:540:10", true);
  ASSERT_EQ(sizes.size(), 44u);
  for (std::size_t i = 0; i < sizes.size(); ++i)
    EXPECT_EQ(std::get<std::int64_t>(sizes[i]), 110 + 10 * std::int64_t(i));
  EXPECT_EQ(parse_range("550:900:50", true).size(), 8u);
}

TEST(StudyRange, bad_ranges_are_refused) {
  for (const char* bad : {"1:2", "1:2:3:4", "a:b:c", "1:0:1", "0:1:0", "0:1:-1", "0:1:0.3",
                          "1.5:3:1", ":1:1", "0:inf:1"}) {
    const bool integer = std::string(bad) == "1.5:3:1";
    EXPECT_THROW(parse_range(bad, integer), StudyError) << bad;
  }
}

// The issue's example: 2 x 3 x 2 + 2 = 14 runs.
const char* example = R"(
name = "quick"
[run]
T = 10
save-every = 100
[analyze]
from = 2
[[grid]]
N = [100, 200]
In = "0.3:0.7:0.2"
seeds = 2
[[grid]]
N = 500
If = [0, 0.01]
seeds = [7]
T = 20
)";

// A run's folder is named by the options in which it differs from the study's fixed ones (and
// shoal's defaults), then its seed: the same run has the same name whichever grid names it.
TEST(StudyExpand, the_issue_example_against_a_hand_written_list) {
  const std::vector<shoal::study::Run> runs = runs_of(example);
  const std::vector<std::string> names = {
      "N100_In0.3_seed1", "N100_In0.3_seed2", "N100_seed1",       "N100_seed2",  // In 0.5: the default
      "N100_In0.7_seed1", "N100_In0.7_seed2", "N200_In0.3_seed1", "N200_In0.3_seed2",
      "N200_seed1",       "N200_seed2",       "N200_In0.7_seed1", "N200_In0.7_seed2",
      "N500_If0_T20_seed7", "N500_T20_seed7"};
  ASSERT_EQ(runs.size(), names.size());
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].name, names[i]);
  // Every option resolved: the defaults, then [run], then the grid.
  const shoal::study::Run& first = runs[0];
  EXPECT_EQ(first.run.at("N"), Value(std::int64_t(100)));
  EXPECT_EQ(first.run.at("In"), Value(0.3));
  EXPECT_EQ(first.run.at("Ia"), Value(9.0));   // the default
  EXPECT_EQ(first.run.at("If"), Value(0.01));  // the default
  EXPECT_EQ(first.run.at("T"), Value(10.0));   // [run], an integer read as a float
  EXPECT_EQ(first.run.at("seed"), Value(std::int64_t(1)));
  EXPECT_EQ(first.analyze.at("from"), Value(2.0));
  EXPECT_EQ(first.steps, 1000);
  EXPECT_EQ(first.frames, 11);
  EXPECT_EQ(runs[4].run.at("In"), Value(0.7));
  const shoal::study::Run& last = runs.back();
  EXPECT_EQ(last.run.at("T"), Value(20.0));  // the grid overrides [run]
  EXPECT_EQ(last.run.at("If"), Value(0.01));
  EXPECT_EQ(last.run.at("seed"), Value(std::int64_t(7)));
  EXPECT_EQ(last.steps, 2000);
  EXPECT_EQ(runs[12].run.at("If"), Value(0.0));
  for (const shoal::study::Run& r : runs) EXPECT_EQ(r.grids.size(), 1u);
}

TEST(StudyExpand, the_order_of_keys_in_the_file_does_not_change_names_or_order) {
  const std::vector<shoal::study::Run> a = runs_of("name = 'a'\n[[grid]]\nN = [10, 20]\nIa = [1, 2]\n");
  const std::vector<shoal::study::Run> b = runs_of("name = 'a'\n[[grid]]\nIa = [1, 2]\nN = [10, 20]\n");
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].name, b[i].name);
  EXPECT_EQ(a[0].name, "N10_Ia1_seed1");
  EXPECT_EQ(a[1].name, "N10_Ia2_seed1");  // the later key varies fastest
  EXPECT_EQ(a[2].name, "N20_Ia1_seed1");
}

TEST(StudyExpand, the_attribute_spellings_I_a_I_n_I_f_name_the_same_runs) {
  // I_a, I_n, I_f (the trajectory's attributes) are Ia, In, If here too: the same runs, the same
  // folder names and keys, however a study spells them.
  const std::vector<shoal::study::Run> a =
      runs_of("name = 'a'\n[run]\nI_f = 0.02\n[[grid]]\nN = [10, 20]\nI_a = [1, 2]\n");
  const std::vector<shoal::study::Run> b =
      runs_of("name = 'a'\n[run]\nIf = 0.02\n[[grid]]\nN = [10, 20]\nIa = [1, 2]\n");
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].run, b[i].run);
  }
  EXPECT_EQ(a[1].name, "N10_Ia2_seed1");
  EXPECT_EQ(a[1].run.at("If"), Value(0.02));
  EXPECT_EQ(a[1].run.count("I_a"), 0u);
  const Filter f("I_a=2");
  EXPECT_EQ(std::count_if(a.begin(), a.end(),
                          [&](const shoal::study::Run& r) { return f.accepts(r); }),
            2);
  // One option under two names, in one table or one grid, is given twice.
  EXPECT_NE(error_of("name = 'a'\n[run]\nIn = 1\nI_n = 2\n").find(
                "keys 'I_n' and 'In' are one option: give it once"),
            std::string::npos)
      << error_of("name = 'a'\n[run]\nIn = 1\nI_n = 2\n");
  EXPECT_NE(error_of("name = 'a'\n[[grid]]\nIa = [1]\nI_a = [2]\n").find(
                "keys 'I_a' and 'Ia' are one option: give it once"),
            std::string::npos)
      << error_of("name = 'a'\n[[grid]]\nIa = [1]\nI_a = [2]\n");
}

TEST(StudyExpand, a_study_is_the_union_of_its_grids) {
  // Grid 2 names N = 100 at the default I_f (0.01) with seeds 1-2: the runs of grid 1.
  const std::vector<shoal::study::Run> runs = runs_of(R"(
name = "u"
[[grid]]
N = 100
seeds = 3
[[grid]]
N = 100
If = [0.01, 0.1]
seeds = 2
)");
  std::vector<std::string> names;
  for (const shoal::study::Run& r : runs) names.push_back(r.name);
  EXPECT_EQ(names, (std::vector<std::string>{"N100_seed1", "N100_seed2", "N100_seed3",
                                             "N100_If0.1_seed1", "N100_If0.1_seed2"}));
  EXPECT_EQ(runs[0].grids, (std::vector<int>{1, 2}));
  EXPECT_EQ(runs[2].grids, (std::vector<int>{1}));
  EXPECT_EQ(runs[3].grids, (std::vector<int>{2}));
}

TEST(StudyExpand, seeds_as_a_count_a_list_or_a_range) {
  EXPECT_EQ(runs_of("name='s'\n[[grid]]\nN=10\nseeds=3\n").size(), 3u);
  const std::vector<shoal::study::Run> listed = runs_of("name='s'\n[[grid]]\nN=10\nseeds=[7, 9]\n");
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[1].name, "N10_seed9");
  EXPECT_EQ(runs_of("name='s'\n[[grid]]\nN=10\nseeds='3:11:4'\n").size(), 3u);
  // No seeds: the [run] seed (or the default 1).
  EXPECT_EQ(runs_of("name='s'\n[run]\nseed=4\n[[grid]]\nN=10\n")[0].name, "N10_seed4");
  EXPECT_EQ(runs_of("name='s'\n[[grid]]\nN=10\n")[0].name, "N10_seed1");
}

TEST(StudyExpand, analysis_options_may_vary_by_grid_and_name_their_runs) {
  const std::vector<shoal::study::Run> runs = runs_of("name='a'\n[analyze]\nevery=2\n[[grid]]\nN=10\n"
                                        "[[grid]]\nN=10\nevery=[1, 2]\n");
  ASSERT_EQ(runs.size(), 2u);  // every = 2 is [analyze]'s: the first grid's run
  EXPECT_EQ(runs[0].name, "N10_seed1");
  EXPECT_EQ(runs[0].grids, (std::vector<int>{1, 2}));
  EXPECT_EQ(runs[1].name, "N10_every1_seed1");
  EXPECT_EQ(runs[1].analyze.at("every"), Value(std::int64_t(1)));
}

TEST(StudyFile, every_bad_study_file_names_its_problem) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"name='b'\nfoo=1\n[[grid]]\nN=10\n", "unknown key 'foo'"},
      {"name='b'\n[run]\nNN=10\n[[grid]]\nN=10\n", "[run]: unknown key 'NN'"},
      {"name='b'\n[run]\nfrom=10\n[[grid]]\nN=10\n", "belongs in [analyze]"},
      {"name='b'\n[analyze]\nbogus=1\n[[grid]]\nN=10\n", "[analyze]: unknown key 'bogus'"},
      {"name='b'\n[[grid]]\nM=10\n", "grid 1: unknown key 'M'"},
      // A misspelt key gets the suggestion a config file's gets (options::nearest).
      {"name='b'\n[run]\nsave_every=10\n[[grid]]\nN=10\n",
       "[run]: unknown key 'save_every'; did you mean 'save-every'?"},
      {"name='b'\n[analyze]\ncorr_min_size=5\n[[grid]]\nN=10\n",
       "[analyze]: unknown key 'corr_min_size'; did you mean 'corr-min-size'?"},
      {"name='b'\n[run]\ncorr_min_size=5\n[[grid]]\nN=10\n",
       "[run]: unknown key 'corr_min_size'; did you mean 'corr-min-size'? (it belongs in "
       "[analyze])"},
      {"name='b'\n[[grid]]\nN=10\nsave_every=[10, 20]\n",
       "grid 1: unknown key 'save_every'; did you mean 'save-every'?"},
      {"name='b'\n[[grid]]\nN=10\nseed=[1]\nlable='x'\n", "did you mean 'label'?"},
      {"nmae='b'\n[[grid]]\nN=10\n", "unknown key 'nmae'; did you mean 'name'?"},
      {"name='b'\n[[grid]]\nN=10\n[[grid]]\n", "grid 2 sets no option: an empty grid"},
      {"name='b'\n[[grid]]\nN=[]\n", "key 'N' is an empty list"},
      {"name='b'\n[[grid]]\nN='10:5:1'\n", "bad range \"10:5:1\""},
      {"name='b'\n[[grid]]\nIn='0.1:0.5:0.3'\n", "do not land on the stop"},
      {"name='b'\n[[grid]]\nN=[100, 0]\n", "grid 1 (N = 0): key 'N' in this run must be from 1 to 2147483647 (got 0)"},
      {"name='b'\n[[grid]]\nN=10\ngamma=[0.5, 2]\n", "grid 1 (N = 10, gamma = 2): key 'gamma' in this run must be in [0, 1] (got 2)"},
      {"name='b'\n[[grid]]\nN=10\n[[grid]]\nN=10\nIn=-1\n", "grid 2 (N = 10, In = -1): key 'In' in this run must be at least 0 (got -1)"},
      {"name='b'\n[[grid]]\nN=10\nflow='fast'\n", "key 'flow' in this run must be one of direct, fmm, auto (got 'fast')"},
      {"name='b'\n[[grid]]\nN=10\ndt=0.3\n", "--T 10 is not a multiple of --dt 0.3"},
      {"name='b'\n[[grid]]\nN=10\nT=0.005\n", "--dt 0.01 is larger than --T 0.005"},
      {"name='b'\n[[grid]]\nN=10\nevery=0\n", "key 'every' in [analyze] of this run must be at least 1 (got 0)"},
      {"name='b'\n[[grid]]\nN='abc'\n", "key 'N' must be an integer (got 'abc')"},
      {"name='b'\n[[grid]]\nN=10.5\n", "key 'N' must be an integer"},
      {"name='b'\n[[grid]]\nflow='a:b:c'\n", "key 'flow' takes no range"},
      {"name='b'\n[[grid]]\nN=[10, 10]\n", "lists 10 twice"},
      {"name='b'\n[[grid]]\nN=10\nout='x.h5'\n", "key 'out' is set by the sweep"},
      {"name='b'\n[run]\noverwrite=true\n[[grid]]\nN=10\n", "key 'overwrite' is set by the sweep"},
      {"name='b'\n[run]\nN=[10, 20]\n[[grid]]\nN=10\n", "takes one value here"},
      {"name='b'\n[[grid]]\nN=10\nseeds=0\n", "'seeds' must be at least 1"},
      {"name='b'\n[[grid]]\nN=10\nseeds=2\nseed=3\n", "give 'seeds' or 'seed', not both"},
      {"name='b'\n[[grid]]\nN=10\nseeds=[-1]\n", "key 'seed' in this run must be from 0 to"},
      {"[[grid]]\nN=10\n", "the study has no name"},
      {"name='b'\n", "the study has no [[grid]]"},
      {"name='b'\ngrid=3\n", "'grid' must be tables"},
      {"name='b'\nrun=3\n[[grid]]\nN=1\n", "'run' must be a table"},
      {"name='b'\n[[grid]\nN=10\n", "s.toml:2"},  // a TOML syntax error, with its line
      {"name='b'\nname='c'\n[[grid]]\nN=10\n", "s.toml:2"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string message = error_of(text);
    EXPECT_NE(message.find(expected), std::string::npos)
        << "study:\n" << text << "message: " << message << "\nexpected: " << expected;
  }
}

TEST(StudyFile, the_output_folder_is_beside_the_file_or_as_named) {
  EXPECT_EQ(parse_study("name='a'\n[[grid]]\nN=1\n", "dir/quick.toml").out, "dir/quick");
  EXPECT_EQ(parse_study("name='a'\nout='runs'\n[[grid]]\nN=1\n", "dir/quick.toml").out,
            "dir/runs");
}

TEST(StudyFilter, only_selects_runs_by_their_options_and_grids) {
  const std::vector<shoal::study::Run> runs = runs_of(example);
  auto count = [&](const std::string& text) {
    const Filter f(text);
    return std::count_if(runs.begin(), runs.end(), [&](const shoal::study::Run& r) { return f.accepts(r); });
  };
  EXPECT_EQ(count("N=100"), 6);
  EXPECT_EQ(count("N<=200,In>0.4"), 8);
  EXPECT_EQ(count("seed!=1"), 8);
  EXPECT_EQ(count("grid=2"), 2);
  EXPECT_EQ(count("T=20,If=0"), 1);
  EXPECT_EQ(count("flow=auto"), 14);
  EXPECT_EQ(count("flow=fmm"), 0);
  for (const char* bad : {"N", "N~3", "X=1", "N="})
    EXPECT_THROW(Filter{bad}, StudyError) << bad;
  try {
    Filter{"save_every=10"};
    ADD_FAILURE() << "no error";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("--only: unknown key 'save_every'; did you mean "
                                         "'save-every'?"),
              std::string::npos)
        << e.what();
  }
}

TEST(StudyTableS1, expands_to_the_count_its_comments_explain) {
  const Study s1 = read_study(std::string(shoal::test::source_folder()) + "/studies/table-s1.toml");
  const std::vector<shoal::study::Run> runs = expand(s1);
  ASSERT_EQ(s1.grids.size(), 30u);
  // Per grid: 16 + 84 + 375 + 30 + 42 + 9 = 556 runs named, 17 of them twice.
  const std::vector<std::size_t> per_grid = {5, 5, 5, 1, 44, 8, 1, 1, 5, 1, 7, 1, 1, 7, 1, 6, 1,
                                             300, 60, 15, 30, 10, 1, 10, 10, 10, 1, 3, 3, 3};
  std::size_t named = 0;
  for (const Grid& g : s1.grids) {
    std::size_t in_grid = 0;
    for (const shoal::study::Run& r : runs) in_grid += std::count(r.grids.begin(), r.grids.end(), g.index);
    EXPECT_EQ(in_grid, per_grid[std::size_t(g.index - 1)]) << "grid " << g.index;
    named += in_grid;
  }
  EXPECT_EQ(named, 556u);
  EXPECT_EQ(runs.size(), 539u);
  std::size_t shared = 0;
  for (const shoal::study::Run& r : runs) shared += r.grids.size() > 1;
  EXPECT_EQ(shared, 17u);
  std::set<std::string> names;
  for (const shoal::study::Run& r : runs) {
    names.insert(r.name);
    EXPECT_EQ(r.steps, 100000) << r.name;  // T = 1000 at dt = 0.01
  }
  EXPECT_EQ(names.size(), runs.size());
}

TEST(StudyQuick, expands_and_every_run_is_short) {
  const std::vector<shoal::study::Run> runs = expand(read_study(std::string(shoal::test::source_folder()) + "/studies/quick.toml"));
  EXPECT_EQ(runs.size(), 6u + 2 + 2 + 3);
  for (const shoal::study::Run& r : runs) EXPECT_LE(r.N, 200);
}

}  // namespace

// The paper's studies (docs/PAPER.md) parse and expand as they are committed: 2 x 40 + 2 x 10
// runs of the mills; 5 (I_a, I_n) x 10 sizes + 4 sizes x 2 seeds without flow for xi; 5 (I_a, I_n)
// x 5 seeds at N = 100 for the scaling, every one its own run.
TEST(StudyPaper, the_paper_studies_expand_to_their_counts) {
  const std::string studies = std::string(shoal::test::source_folder()) + "/studies/";
  EXPECT_EQ(expand(read_study(studies + "paper-mills.toml")).size(), 100u);
  EXPECT_EQ(expand(read_study(studies + "paper-xi.toml")).size(), 58u);
  const std::vector<shoal::study::Run> scaling = expand(read_study(studies + "paper-scaling.toml"));
  EXPECT_EQ(scaling.size(), 25u);
  std::set<std::string> names;
  for (const shoal::study::Run& r : scaling) {
    names.insert(r.name);
    EXPECT_EQ(r.N, 100) << r.name;
  }
  EXPECT_EQ(names.size(), 25u);
}
