// The options model (include/shoal/options/): config.toml round trips to the bit, config tables
// (booleans, unknown keys, types, duplicates), one range rule for every option, the command line.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "shoal/config/config.hpp"

namespace {

using shoal::RunOptions;
using shoal::UsageError;
using shoal::analysis::AnalyzeOptions;
namespace opt = shoal::options;

/// The message of the UsageError that f throws ("" if none).
template <class F>
std::string usage_error(F f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

toml::table parse(const std::string& text) { return toml::parse(text); }

std::string temporary_file(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("shoal-options-" + std::to_string(getpid()) + "-" + name))
      .string();
}

/// Every option's value, bit for bit (doubles compared by their bits).
template <class O>
void expect_same_options(const std::vector<opt::Option<O>>& list, const O& a, const O& b) {
  for (const opt::Option<O>& o : list) {
    const auto x = o.get(a), y = o.get(b);
    ASSERT_EQ(x.has_value(), y.has_value()) << o.spec.key;
    if (!x) continue;
    if (const double* d = std::get_if<double>(&*x)) {
      const double e = std::get<double>(*y);
      EXPECT_EQ(std::memcmp(d, &e, sizeof e), 0) << o.spec.key << ": " << *d << " vs " << e;
    } else {
      EXPECT_EQ(*x, *y) << o.spec.key;
    }
  }
}

TEST(Options, config_toml_reads_back_to_exactly_the_same_options) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    RunOptions run;
    run.N = 1 + std::int64_t(gen() % 100000);
    run.params.I_a = 20 * unit(gen);
    run.params.I_n = unit(gen) * std::pow(10.0, -double(gen() % 5));
    run.params.I_f = unit(gen) * 1e-3;
    run.params.gamma = unit(gen);
    run.params.dt = 1e-3;
    run.T = 1e-3 * double(1 + gen() % 100000);  // a multiple of dt up to round-off
    run.seed = gen() >> 1;                      // up to 2^63 - 1
    run.out = "odd \"name\" \\ with\ttab and é.h5";
    run.init = trial % 2 ? "from.h5" : "";
    run.overwrite = trial % 3 == 0;
    run.quiet = trial % 2 == 0;
    run.save_every = 1 + std::int64_t(gen() % 1000);
    run.checkpoint_every = trial % 2 ? 0 : 7;
    run.flow = "fmm";
    run.flow_tol = std::pow(10.0, -1 - 12 * unit(gen));
    run.delaunay = "rebuild";
    run.overlap = "on";
    run.params.flow_switch_distance = trial % 3 == 1 ? 0.0 : 0.2 * unit(gen);
    run.initial_headings = run.init.empty() && trial % 4 == 0 ? "aligned" : "random";
    AnalyzeOptions analyze;
    analyze.from = 100 * unit(gen);
    analyze.to = trial % 2 ? analyze.from + unit(gen) : std::numeric_limits<double>::infinity();
    analyze.every = 3;
    analyze.clusters = trial % 2 == 0;
    analyze.hdbscan.allow_single_cluster = false;
    analyze.corr_bin_width = unit(gen) + 1e-3;
    analyze.corr_min_polarization = unit(gen);
    if (trial % 2) {
      analyze.turn = true;
      analyze.turn_from = unit(gen);
      analyze.turn_to = 2 + unit(gen);
      analyze.turn_fish = {0, 1, 2, 3, 7, 9, 10};
      analyze.turn_max_lag = unit(gen) + 0.1;
    }

    const std::string file = temporary_file("config.toml");
    shoal::write_config(file, run, analyze);
    const shoal::ConfigTables tables = shoal::read_config_file(file);
    std::filesystem::remove(file);
    const RunOptions run_back = shoal::run_options_from(tables.run, "config.toml");
    const AnalyzeOptions analyze_back = shoal::analyze_options_from(tables.analyze, "config.toml");
    // The file names come back from the config file's folder.
    const std::filesystem::path folder = std::filesystem::path(file).parent_path();
    RunOptions run_there = run;
    run_there.out = (folder / run.out).string();
    if (!run.init.empty()) run_there.init = (folder / run.init).string();
    expect_same_options(shoal::run_options(), run_there, run_back);
    expect_same_options(shoal::analyze_options(), analyze, analyze_back);
    EXPECT_EQ(run_back.seed, run.seed);
    EXPECT_EQ(run_back.out, folder.string() + "/" + run.out);
    EXPECT_EQ(analyze_back.turn_fish, analyze.turn_fish);
    // The keys read back are the options written: every one with a value.
    EXPECT_TRUE(run_back.was_given("N"));
    EXPECT_EQ(run_back.was_given("init"), !run.init.empty());
    EXPECT_EQ(run_back.was_given("checkpoint-every"), run.checkpoint_every != 0);
  }
}

TEST(Options, config_booleans_are_true_or_false) {
  const RunOptions o = shoal::run_options_from(parse("overwrite = true\nquiet = true\n"), "a");
  EXPECT_TRUE(o.overwrite);
  EXPECT_TRUE(o.quiet);
  EXPECT_TRUE(o.was_given("overwrite"));
  EXPECT_FALSE(o.was_given("N"));
  const AnalyzeOptions a =
      shoal::analyze_options_from(parse("clusters = false\nallow-single-cluster = false\n"), "a");
  EXPECT_FALSE(a.clusters);
  EXPECT_FALSE(a.hdbscan.allow_single_cluster);
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("overwrite = \"yes\""), "config file 'a.toml'"); }),
            "key 'overwrite' in config file 'a.toml' must be true or false (got 'yes')");
}

TEST(Options, tables_name_the_unknown_key_the_nearest_one_and_the_wrong_type) {
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("save_every = 5"), "config file 'a.toml'"); }),
            "unknown key 'save_every' in config file 'a.toml'; did you mean 'save-every'?");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("colour = 5"), "config file 'a.toml'"); }),
            "unknown key 'colour' in config file 'a.toml'");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("N = 1.5"), "study 'q.toml', grid 2"); }),
            "key 'N' in study 'q.toml', grid 2 must be an integer (got 1.5)");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("Ia = -1"), "config file 'a.toml'"); }),
            "key 'Ia' in config file 'a.toml' must be at least 0 (got -1)");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("flow = \"fast\""), "config file 'a.toml'"); }),
            "key 'flow' in config file 'a.toml' must be one of direct, fmm, auto (got 'fast')");
  // An integer is a real, so Ia = 9 is 9.0.
  EXPECT_EQ(shoal::run_options_from(parse("Ia = 4"), "a").params.I_a, 4.0);
  // --config is a command-line option, not a key; nor is analyze's input.
  EXPECT_NE(usage_error([] { shoal::run_options_from(parse("config = \"b.toml\""), "a"); }), "");
  EXPECT_NE(usage_error([] { shoal::analyze_options_from(parse("input = \"r.h5\""), "a"); }), "");
}

TEST(Options, a_config_file_holds_run_and_analyze_tables_and_each_key_once) {
  const shoal::ConfigTables t = shoal::split_config(
      parse("N = 20\n[run]\nT = 2\n[analyze]\nevery = 4\n"), "config file 'a.toml'");
  EXPECT_EQ(shoal::run_options_from(t.run, "a").N, 20);
  EXPECT_EQ(shoal::run_options_from(t.run, "a").T, 2.0);
  EXPECT_EQ(shoal::analyze_options_from(t.analyze, "a").every, 4);
  EXPECT_EQ(usage_error([] { shoal::split_config(parse("N = 20\n[run]\nN = 30\n"), "config file 'a.toml'"); }),
            "key 'N' given twice in config file 'a.toml': at the top level and in [run]");
  EXPECT_EQ(usage_error([] { shoal::split_config(parse("[analyse]\nevery = 2\n"), "config file 'a.toml'"); }),
            "unknown table [analyse] in config file 'a.toml' (a config file holds [run] and "
            "[analyze]); did you mean [analyze]?");
  // A file: a key twice in one table is the parser's error, with the file and the line.
  const std::string file = temporary_file("twice.toml");
  { std::ofstream(file) << "N = 3\nN = 4\n"; }
  const std::string message = usage_error([&] { shoal::read_config_file(file); });
  std::filesystem::remove(file);
  EXPECT_NE(message.find("config file '" + file + "', line 2"), std::string::npos) << message;
  EXPECT_NE(message.find("given twice"), std::string::npos) << message;
  EXPECT_EQ(usage_error([] { shoal::read_config_file("/nonexistent/a.toml"); }),
            "cannot read config file '/nonexistent/a.toml': no such file");
}

/// One rule for every number: its range's ends are accepted where closed and refused where open,
/// and a value past either end is refused, from a table as from the command line.
template <class O>
void check_every_range(const std::vector<opt::Option<O>>& list) {
  for (const opt::Option<O>& option : list) {
    const opt::Spec& s = option.spec;
    if (s.kind != opt::Kind::integer && s.kind != opt::Kind::real) continue;
    SCOPED_TRACE(s.key);
    auto value = [&](double v) {
      return s.kind == opt::Kind::integer ? opt::Value(std::int64_t(v)) : opt::Value(v);
    };
    const double step = s.kind == opt::Kind::integer ? 1.0 : 1e-9 * std::max(1.0, std::abs(s.range.lo));
    if (std::isfinite(s.range.lo)) {
      EXPECT_NE(usage_error([&] { opt::check(s, value(s.range.lo - step), "x"); }), "");
      EXPECT_EQ(usage_error([&] { opt::check(s, value(s.range.lo), "x"); }) != "", s.range.lo_open);
    }
    if (std::isfinite(s.range.hi) && s.range.hi < 9e18) {
      EXPECT_NE(usage_error([&] { opt::check(s, value(s.range.hi + step), "x"); }), "");
      EXPECT_EQ(usage_error([&] { opt::check(s, value(s.range.hi), "x"); }) != "", s.range.hi_open);
    }
    if (s.kind == opt::Kind::real) {
      for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL})
        EXPECT_NE(usage_error([&] { opt::check(s, opt::Value(bad), "x"); }), "");
    }
  }
}

TEST(Options, every_number_has_one_range_rule) {
  check_every_range(shoal::run_options());
  check_every_range(shoal::analyze_options());
  // The model's parameters all have a range, and the physical ones their units.
  for (const opt::Option<RunOptions>& o : shoal::run_options()) {
    const std::string& k = o.spec.key;
    if (k == "N" || k == "Ia" || k == "In" || k == "If" || k == "gamma" || k == "dt" || k == "T")
      EXPECT_FALSE(o.spec.range.text(o.spec.kind).empty()) << k;
    if (k == "Ia" || k == "In" || k == "If" || k == "dt" || k == "T") EXPECT_FALSE(o.spec.units.empty()) << k;
  }
  // The issue's cases.
  auto refused = [](const std::string& toml) {
    return usage_error([&] { shoal::run_options_from(parse(toml), "a"); });
  };
  EXPECT_NE(refused("Ia = -1"), "");
  EXPECT_NE(refused("In = -1"), "");
  EXPECT_NE(refused("dt = 1000"), "");
  EXPECT_EQ(refused("dt = 1\nT = 1"), "");
  EXPECT_EQ(usage_error([] { shoal::analyze_options_from(parse("turn-max-lag = 0"), "a"); }),
            "key 'turn-max-lag' in [analyze] of a must be positive (got 0)");
}

TEST(Options, every_option_has_help_and_every_real_its_units_unless_a_pure_number) {
  // The command-line reference (docs/reference/cli/) is made from these: an option without a
  // help line would show there as a hole, and a quantity without its units as a bare number.
  const std::vector<std::string> pure = {"gamma", "flow-tol", "corr-min-polarization", "turn-fit",
                                         "single-cluster-margin"};
  auto check = [&](const std::vector<opt::Spec>& specs) {
    for (const opt::Spec& s : specs) {
      EXPECT_FALSE(s.help.empty()) << s.key;
      const bool is_pure = std::find(pure.begin(), pure.end(), s.key) != pure.end();
      if (s.kind == opt::Kind::real) EXPECT_TRUE(!s.units.empty() || is_pure) << s.key;
      else EXPECT_FALSE(is_pure) << s.key;
    }
  };
  check(opt::specs_of(shoal::run_options()));
  check(opt::specs_of(shoal::analyze_options()));
}

TEST(Options, seeds_cover_a_toml_integer_and_nothing_else) {
  const opt::Spec& seed = shoal::run_options()[7].spec;
  ASSERT_EQ(seed.key, "seed");
  EXPECT_EQ(shoal::run_options_from(parse("seed = 9223372036854775807"), "a").seed,
            9223372036854775807ull);
  EXPECT_EQ(shoal::run_options_from(parse("seed = 0"), "a").seed, 0u);
  const std::string range = " must be from 0 to 9223372036854775807 (got ";
  EXPECT_EQ(usage_error([&] { opt::check(seed, opt::parse_text(seed, "-1", "--seed"), "--seed"); }),
            "--seed" + range + "-1)");
  for (const char* big : {"9223372036854775808", "18446744073709551615", "18446744073709551616",
                          "1000000000000000000000000"})
    EXPECT_EQ(usage_error([&] { opt::parse_text(seed, big, "--seed"); }), "--seed" + range + big + ")");
  EXPECT_EQ(usage_error([&] { opt::parse_text(seed, "1e3", "--seed"); }),
            "--seed must be an integer (got '1e3')");
}

TEST(Options, T_must_be_a_multiple_of_dt) {
  EXPECT_EQ(shoal::steps_to_reach(0.3, 0.1), 3);  // 2.9999999999999996 steps: round-off
  EXPECT_EQ(shoal::steps_to_reach(10, 0.01), 1000);
  EXPECT_EQ(shoal::steps_to_reach(0.016, 0.01), -1);
  EXPECT_EQ(shoal::steps_to_reach(4.005, 0.01), -1);
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("T = 0.016"), "a"); }),
            "--T 0.016 is not a multiple of --dt 0.01 (1.6 steps): give --T 0.01 or 0.02");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("T = 0.3\ndt = 0.1"), "a"); }), "");
}

// Found by the config fuzzer under UBSan: T / dt past the int64 range was cast to a step count.
TEST(Options, a_T_of_more_steps_than_a_run_may_take_is_refused) {
  EXPECT_EQ(shoal::steps_to_reach(9223372036854775807.0, 0.01), -1);
  EXPECT_EQ(shoal::steps_to_reach(1e300, 1e-300), -1);
  EXPECT_EQ(shoal::steps_to_reach(double(shoal::max_steps) / 100, 0.01), shoal::max_steps);
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("N = 100\nT = 9223372036854775807"), "a"); }),
            "--T 9223372036854775808 is 922337203685477580800 steps of --dt 0.01, more than a run "
            "may take (2^53)");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("T = 1e300\ndt = 1e-300"), "a"); }),
            "--T 1e+300 is inf steps of --dt 1e-300, more than a run may take (2^53)");
}

TEST(Options, the_command_line_names_the_option_and_suggests_the_nearest) {
  const std::vector<opt::Spec> specs = opt::specs_of(shoal::run_options());
  auto line_error = [&](std::vector<std::string> args) {
    return usage_error([&] { opt::parse_command_line(specs, args, "shoal run"); });
  };
  EXPECT_EQ(line_error({"--n", "500"}), "unknown option --n; did you mean --N? (shoal run --help)");
  EXPECT_EQ(line_error({"--save_every", "5"}),
            "unknown option --save_every; did you mean --save-every? (shoal run --help)");
  EXPECT_EQ(line_error({"--bogus", "3"}), "unknown option --bogus (shoal run --help)");
  EXPECT_EQ(line_error({"--N", "5", "--N", "6"}), "--N given twice (shoal run --help)");
  EXPECT_EQ(line_error({"--N"}), "--N needs a value (INT) (shoal run --help)");
  EXPECT_EQ(line_error({"--overwrite=yes"}), "--overwrite takes no value (shoal run --help)");
  EXPECT_EQ(line_error({"500"}), "unexpected argument '500' (shoal run --help)");
  EXPECT_EQ(line_error({"--N", "abc"}), "--N must be an integer (got 'abc')");
  EXPECT_EQ(line_error({"--Ia", "-1"}), "--Ia must be at least 0 (got -1)");
  EXPECT_EQ(line_error({"--dt", "1000"}), "--dt must be in (0, 1] (got 1000)");
  EXPECT_EQ(line_error({"--If", "nan"}), "--If must be a finite number, at least 0 (got nan)");
  EXPECT_EQ(line_error({"--kokkos-threads=0"}), "--kokkos-threads must be at least 1 (got 0)");

  const opt::CommandLine line = opt::parse_command_line(
      specs, {"--N=40", "--Ia", "-0", "--overwrite", "--kokkos-threads", "2", "--kokkos-numa=1"},
      "shoal run");
  RunOptions o;
  opt::apply(shoal::run_options(), line.assignments, o, &o.given);
  EXPECT_EQ(o.N, 40);
  EXPECT_EQ(o.params.I_a, 0.0);
  EXPECT_TRUE(o.overwrite);
  EXPECT_EQ(line.kokkos_threads, 2);
  EXPECT_EQ(line.kokkos, std::vector<std::string>{"--kokkos-numa=1"});
  EXPECT_TRUE(o.was_given("Ia"));
  EXPECT_FALSE(o.was_given("T"));
  EXPECT_THROW((void)o.was_given("Na"), std::logic_error);  // a typo in the code, not the input
}

TEST(Options, the_attribute_spellings_I_a_I_n_I_f_are_aliases_of_Ia_In_If) {
  // The HDF5 attributes say I_a, the options Ia: either names the one option.
  const std::vector<opt::Spec> specs = opt::specs_of(shoal::run_options());
  const opt::CommandLine line =
      opt::parse_command_line(specs, {"--I_a", "3.5", "--I_n=0.25", "--I_f", "0.01"}, "shoal run");
  RunOptions o;
  opt::apply(shoal::run_options(), line.assignments, o, &o.given);
  EXPECT_EQ(o.params.I_a, 3.5);
  EXPECT_EQ(o.params.I_n, 0.25);
  EXPECT_EQ(o.params.I_f, 0.01);
  EXPECT_TRUE(o.was_given("Ia") && o.was_given("In") && o.was_given("If"));
  const RunOptions c = shoal::run_options_from(
      shoal::split_config(parse("I_a = 4\n[run]\nI_n = 0.5\nI_f = 0.02\n"), "a").run, "a");
  EXPECT_EQ(c.params.I_a, 4.0);
  EXPECT_EQ(c.params.I_n, 0.5);
  EXPECT_EQ(c.params.I_f, 0.02);
  EXPECT_TRUE(c.was_given("Ia"));
  // Messages name the option as it was given; twice under two names is twice (a table's keys
  // in toml++'s order).
  auto line_error = [&](std::vector<std::string> args) {
    return usage_error([&] { opt::parse_command_line(specs, args, "shoal run"); });
  };
  EXPECT_EQ(line_error({"--I_a", "-1"}), "--I_a must be at least 0 (got -1)");
  EXPECT_EQ(line_error({"--Ia", "1", "--I_a", "2"}),
            "--I_a given twice (as --Ia and --I_a) (shoal run --help)");
  EXPECT_EQ(usage_error([] { shoal::run_options_from(parse("I_f = -1"), "config file 'a.toml'"); }),
            "key 'I_f' in config file 'a.toml' must be at least 0 (got -1)");
  EXPECT_EQ(usage_error([] {
              shoal::run_options_from(parse("Ia = 1\nI_a = 2\n"), "config file 'a.toml'");
            }),
            "keys 'I_a' and 'Ia' in config file 'a.toml' are one option (Ia): give it once");
  EXPECT_EQ(usage_error([] {
              const std::string origin = "config file 'a.toml'";
              shoal::run_options_from(
                  shoal::split_config(parse("In = 1\n[run]\nI_n = 2\n"), origin).run, origin);
            }),
            "keys 'I_n' and 'In' in config file 'a.toml' are one option (In): give it once");
  // The help: one row an option, its alias in its help; a written config uses the key.
  const std::string help = opt::help_of(opt::HelpText{"shoal run", "s"}, shoal::run_options());
  EXPECT_EQ(help.find("  --I_a"), std::string::npos) << help;
  EXPECT_NE(help.find("also --I_a"), std::string::npos) << help;
  EXPECT_NE(help.find("also --I_n"), std::string::npos) << help;
  EXPECT_NE(help.find("also --I_f"), std::string::npos) << help;
  const std::string text = shoal::config_toml(c, AnalyzeOptions{});
  EXPECT_NE(text.find("\nIa = 4.0  #"), std::string::npos) << text;
  EXPECT_EQ(text.find("I_a ="), std::string::npos) << text;
}

TEST(Options, the_keys_are_listed_with_their_types) {
  std::set<std::string> keys;
  for (const auto& o : shoal::run_options()) EXPECT_TRUE(keys.insert(o.spec.key).second) << o.spec.key;
  for (const char* k : {"N", "Ia", "In", "If", "gamma", "dt", "T", "seed", "save-every",
                        "checkpoint-every", "flow", "flow-tol", "delaunay", "overlap", "out"})
    EXPECT_TRUE(keys.count(k)) << k;
  EXPECT_EQ(shoal::run_options()[0].spec.kind, opt::Kind::integer);  // N
  EXPECT_EQ(shoal::run_options()[1].spec.kind, opt::Kind::real);     // Ia
}

/// The comment written after `key = value` in config_toml, for the line of key in its table.
std::string written_comment(const std::string& text, const std::string& table,
                            const std::string& key) {
  const std::size_t from = text.find("[" + table + "]\n");
  const std::size_t at = text.find("\n" + key + " = ", from);
  if (from == std::string::npos || at == std::string::npos) return "";
  const std::string line = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
  const std::size_t hash = line.find("  # ");
  return hash == std::string::npos ? "" : line.substr(hash + 4);
}

TEST(Options, a_written_set_false_key_says_what_the_key_means) {
  // `clusters = true  # skip HDBSCAN` read as the opposite of what it is: the help of a set_false
  // option describes --no-KEY, the comment of its key describes the key.
  const std::string text = shoal::config_toml(RunOptions{}, AnalyzeOptions{});
  EXPECT_EQ(written_comment(text, "analyze", "clusters"),
            "find the clusters of each frame (HDBSCAN); false: --no-clusters, skip HDBSCAN");
  EXPECT_EQ(written_comment(text, "analyze", "correlation"),
            "compute the correlation functions C(r); false: --no-correlation, skip the correlation "
            "functions C(r)");
  // Every set_false key of every table: its own description first, then what false does.
  int checked = 0;
  const auto each = [&](const auto& list, const std::string& table) {
    for (const auto& o : list) {
      if (o.spec.flag != opt::Flag::set_false) continue;
      ++checked;
      EXPECT_FALSE(o.spec.key_meaning.empty()) << o.spec.key;
      EXPECT_EQ(written_comment(text, table, o.spec.key),
                o.spec.key_meaning + "; false: --no-" + o.spec.key + ", " + o.spec.help)
          << o.spec.key;
      EXPECT_NE(written_comment(text, table, o.spec.key).rfind(o.spec.help, 0), 0u) << o.spec.key;
    }
  };
  each(shoal::run_options(), "run");
  each(shoal::analyze_options(), "analyze");
  EXPECT_EQ(checked, 2);
  // The other keys keep their help as the comment.
  EXPECT_EQ(written_comment(text, "run", "N"), "number of swimmers");
  EXPECT_EQ(written_comment(text, "analyze", "overwrite"),
            "replace existing --out and --json files");
}

TEST(Options, toml_literals_are_exact) {
  for (const double v : {0.1, 1e-10, 9.0, 1.0 / 3.0, 5e-324, 1.7976931348623157e308, -0.0}) {
    const toml::table t = toml::parse("x = " + opt::toml_literal(opt::Value(v)));
    const double back = t["x"].value<double>().value();
    EXPECT_EQ(std::memcmp(&v, &back, sizeof v), 0) << opt::toml_literal(opt::Value(v));
  }
  EXPECT_EQ(opt::toml_literal(opt::Value(9.0)), "9.0");
  EXPECT_EQ(opt::toml_literal(opt::Value(std::string("a\"b\\c\n"))), "\"a\\\"b\\\\c\\u000a\"");
}

}  // namespace
