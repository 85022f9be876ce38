#include "shoal/cli.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>

#include "shoal/analysis/analyze.hpp"
#include "shoal/run.hpp"
#include "shoal/simulation.hpp"
#include "shoal/version.hpp"

namespace shoal {

namespace {

void add_run_options(CLI::App& run, RunOptions& o) {
  // A value given twice takes the last one: the config file's come first (see with_config).
  run.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  run.add_option("--config", "read options from a TOML file: `key = value` with the flags' "
                             "names (N = 1000, Ia = 9, save-every = 100, ...)");
  run.add_option("--N", o.N, "number of swimmers")->capture_default_str();
  run.add_option("--Ia", o.params.I_a, "alignment intensity I_a")->capture_default_str();
  run.add_option("--In", o.params.I_n, "rotational noise intensity I_n")->capture_default_str();
  run.add_option("--If", o.params.I_f, "dipole intensity I_f")->capture_default_str();
  run.add_option("--gamma", o.params.gamma, "frontal bias of the visual weight, in [0, 1]")
      ->capture_default_str();
  run.add_option("--dt", o.params.dt, "time step")->capture_default_str();
  run.add_option("--T", o.T, "final time")->capture_default_str();
  run.add_option("--seed", o.seed, "seed of the initial condition and the noise")
      ->capture_default_str();
  run.add_option("--init", o.init, "start from the last frame of this trajectory file");
  run.add_option("--out", o.out, "trajectory file to write")->capture_default_str();
  run.add_flag("--overwrite", o.overwrite, "replace an existing --out file");
  run.add_option("--save-every", o.save_every, "steps between saved frames")
      ->capture_default_str();
  run.add_option("--checkpoint-every", o.checkpoint_every,
                 "steps between checkpoints (default: at every saved frame)");
  run.add_option("--restart", o.restart, "continue the run in this file up to --T");
  run.add_option("--backend", o.backend, "execution space: default, serial, openmp, cuda")
      ->capture_default_str();
  run.add_option("--delaunay", o.delaunay,
                 "neighbours of a step: repair (the last step's triangulation, flipped) or "
                 "rebuild; the same run either way")
      ->capture_default_str();
  run.add_flag("--quiet", o.quiet, "no progress display");
  run.add_option("--flow", o.flow,
                 "flow sum: direct, fmm (fast multipole), auto (direct below " +
                     std::to_string(fmm_auto_crossover) + " swimmers)")
      ->capture_default_str();
  run.add_option("--flow-tol", o.flow_tol,
                 "the FMM's tolerance, relative to each far source's term in U and w'")
      ->capture_default_str();
  run.add_option("--overlap", o.overlap,
                 "find the neighbours while the flow is summed: auto (on a GPU, and on CPUs "
                 "from " + std::to_string(overlap_auto_from) +
                     " swimmers), on, off; the same run either way")
      ->capture_default_str();
}

/// The text of the options that need parsing beyond a number.
struct AnalyzeText {
  std::string turn, turn_fish;
};

/// "T0:T1" -> (T0, T1).
void parse_turn(const std::string& text, analysis::AnalyzeOptions& o) {
  const std::size_t colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    o.turn_from = std::stod(text.substr(0, colon), &used);
    if (used != colon) throw std::invalid_argument("trailing text");
    const std::string rest = text.substr(colon + 1);
    o.turn_to = std::stod(rest, &used);
    if (used != rest.size()) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw UsageError("--turn must be T0:T1, two times (got '" + text + "')");
  }
  o.turn = true;
}

/// "0-99,120,130-139" -> the fish indices.
std::vector<int> parse_fish(const std::string& text) {
  std::vector<int> fish;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    try {
      const std::size_t dash = item.find('-', 1);
      std::size_t used = 0;
      const int first = std::stoi(item.substr(0, dash), &used);
      if (used != std::min(dash, item.size())) throw std::invalid_argument("trailing text");
      int last = first;
      if (dash != std::string::npos) {
        const std::string tail = item.substr(dash + 1);
        last = std::stoi(tail, &used);
        if (used != tail.size()) throw std::invalid_argument("trailing text");
      }
      if (last < first) throw std::invalid_argument("reversed range");
      for (int i = first; i <= last; ++i) fish.push_back(i);
    } catch (const std::exception&) {
      throw UsageError("--turn-fish must be indices and ranges like 0-99,120 (got '" + text + "')");
    }
    at = comma + 1;
  }
  return fish;
}

void add_analyze_options(CLI::App& a, analysis::AnalyzeOptions& o, AnalyzeText& text) {
  a.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  a.add_option("input", o.input, "trajectory file written by shoal run")->required();
  a.add_option("--out", o.out, "analysis file to write (default: RUN.analysis.h5)");
  a.add_option("--json", o.json, "summary to write (default: RUN.summary.json)");
  a.add_option("--from", o.from, "analyse the frames from this time on (default: the first)");
  a.add_option("--to", o.to, "... up to this time (default: the last complete frame)");
  a.add_option("--every", o.every, "every K-th frame of that window")->capture_default_str();
  a.add_flag("--overwrite", o.overwrite, "replace existing --out and --json files");
  a.add_flag("--quiet", o.quiet, "no progress display");
  a.add_flag("!--no-clusters", o.clusters, "skip HDBSCAN");
  a.add_option("--min-cluster-size", o.hdbscan.min_cluster_size, "HDBSCAN min_cluster_size")
      ->capture_default_str();
  a.add_option("--min-samples", o.hdbscan.min_samples,
               "HDBSCAN min_samples, counting the point itself (0: the min cluster size)")
      ->capture_default_str();
  a.add_option("--allow-single-cluster", o.hdbscan.allow_single_cluster,
               "let one cluster hold the whole school (true|false; scikit-learn: false)")
      ->capture_default_str();
  a.add_flag("!--no-correlation", o.correlation, "skip the correlation functions C(r)");
  a.add_option("--corr-bin-width", o.corr_bin_width, "bin width of C(r)")->capture_default_str();
  a.add_option("--corr-min-polarization", o.corr_min_polarization,
               "clusters more polarized than this get C(r) and enter the xi(L) fit")
      ->capture_default_str();
  a.add_option("--corr-min-size", o.corr_min_size, "... and at least this many fish")
      ->capture_default_str();
  a.add_option("--turn", text.turn, "analyse the turn in the time window T0:T1");
  a.add_option("--turn-fish", text.turn_fish, "... over these fish (0-99,120; default: all)");
  a.add_option("--turn-cluster", o.turn_cluster,
               "... over this cluster of the turn's first frame (HDBSCAN label)");
  a.add_option("--turn-max-lag", o.turn_max_lag,
               "largest delay considered, in time (default: the whole window)");
  a.add_option("--turn-fit", o.turn_fit, "fit the information speed over this fraction of ranks")
      ->capture_default_str();
}

/// Splits Kokkos's own options (--kokkos-...) from ours.
std::vector<std::string> kokkos_args(int argc, char** argv, std::vector<std::string>& ours) {
  std::vector<std::string> kokkos{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    (a.rfind("--kokkos-", 0) == 0 ? kokkos : ours).push_back(a);
  }
  return kokkos;
}

/// The arguments with a `run --config FILE`'s keys put in as flags right after `run`, so that a
/// flag on the command line, coming later, wins. (CLI11's own config support does not reach
/// subcommands.)
std::vector<std::string> with_config(std::vector<std::string> args, const CLI::App& run) {
  const auto run_at = std::find(args.begin(), args.end(), "run");
  std::string file;
  for (auto a = run_at; a != args.end(); ++a) {
    if (*a == "--config" && a + 1 != args.end()) file = *(a + 1);
    if (a->rfind("--config=", 0) == 0) file = a->substr(9);
  }
  if (run_at == args.end() || file.empty()) return args;

  std::vector<CLI::ConfigItem> items;
  try {
    items = CLI::ConfigTOML().from_file(file);
  } catch (const CLI::Error& e) {
    throw UsageError("cannot read config file '" + file + "': " + e.what());
  }
  std::vector<std::string> from_file;
  for (const CLI::ConfigItem& item : items) {
    if (item.name == "++" || item.name == "--") continue;  // CLI11's section markers
    const bool in_run_section = item.parents.empty() ||
                                (item.parents.size() == 1 && item.parents[0] == "run");
    const CLI::Option* option = run.get_option_no_throw("--" + item.name);
    if (!in_run_section || option == nullptr || item.name == "config") {
      throw UsageError("unknown key '" + item.fullname() + "' in config file '" + file + "'");
    }
    if (option->get_type_size() == 0) {  // a flag: key = true or false
      const std::string value = item.inputs.empty() ? "true" : item.inputs.front();
      if (value != "true" && value != "false") {
        throw UsageError("key '" + item.name + "' in config file '" + file +
                         "' must be true or false");
      }
      if (value == "true") from_file.push_back("--" + item.name);
    } else {
      from_file.push_back("--" + item.name);
      from_file.insert(from_file.end(), item.inputs.begin(), item.inputs.end());
    }
  }
  args.insert(run_at + 1, from_file.begin(), from_file.end());
  return args;
}

}  // namespace

int main_cli(int argc, char** argv) {
  std::vector<std::string> ours;
  std::vector<std::string> kokkos = kokkos_args(argc, argv, ours);

  CLI::App app{"shoal: simulations of massive schools of fish"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "shoal " + version() + ", " + kokkos_configuration());
  RunOptions options;
  CLI::App* run_cmd = app.add_subcommand("run", "simulate a school and write its trajectory");
  add_run_options(*run_cmd, options);
  analysis::AnalyzeOptions analyze_options;
  AnalyzeText analyze_text;
  CLI::App* analyze_cmd =
      app.add_subcommand("analyze", "measure a trajectory: the paper's analyses, to HDF5 and JSON");
  add_analyze_options(*analyze_cmd, analyze_options, analyze_text);

  try {
    ours = with_config(ours, *run_cmd);
    std::vector<std::string> reversed(ours.rbegin(), ours.rend());  // CLI11 takes them reversed
    app.parse(reversed);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 2;
  }
  if (!run_cmd->parsed() && !analyze_cmd->parsed()) {
    std::cout << app.help();
    return 0;
  }
  options.given_N = run_cmd->count("--N") > 0;
  options.given_I_a = run_cmd->count("--Ia") > 0;
  options.given_I_n = run_cmd->count("--In") > 0;
  options.given_I_f = run_cmd->count("--If") > 0;
  options.given_gamma = run_cmd->count("--gamma") > 0;
  options.given_dt = run_cmd->count("--dt") > 0;
  options.given_seed = run_cmd->count("--seed") > 0;
  options.given_save_every = run_cmd->count("--save-every") > 0;
  options.given_checkpoint_every = run_cmd->count("--checkpoint-every") > 0;
  options.given_out = run_cmd->count("--out") > 0;
  options.given_T = run_cmd->count("--T") > 0;
  options.given_flow = run_cmd->count("--flow") > 0;
  options.given_flow_tol = run_cmd->count("--flow-tol") > 0;

  try {
    if (run_cmd->parsed()) validate_options(options);
    if (!analyze_text.turn.empty()) parse_turn(analyze_text.turn, analyze_options);
    if (!analyze_text.turn_fish.empty()) analyze_options.turn_fish = parse_fish(analyze_text.turn_fish);
    if (analyze_cmd->parsed() && !analyze_options.turn &&
        (!analyze_text.turn_fish.empty() || analyze_cmd->count("--turn-cluster") > 0))
      throw UsageError("--turn-fish and --turn-cluster need --turn T0:T1");
    std::vector<char*> kargv;
    for (auto& a : kokkos) kargv.push_back(a.data());
    int kargc = int(kargv.size());
    kargv.push_back(nullptr);
    Kokkos::ScopeGuard guard(kargc, kargv.data());
    return run_cmd->parsed() ? run(options) : analysis::analyze(analyze_options);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace shoal
