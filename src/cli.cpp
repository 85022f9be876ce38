#include "shoal/cli.hpp"

#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>

#include "shoal/run.hpp"
#include "shoal/version.hpp"

namespace shoal {

namespace {

void add_run_options(CLI::App& run, RunOptions& o) {
  run.set_config("--config", "", "read options from a TOML file (key = value, as the flags)");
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
  run.add_flag("--quiet", o.quiet, "no progress display");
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

  try {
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
  }
  if (!run_cmd->parsed()) {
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

  try {
    validate_options(options);
    std::vector<char*> kargv;
    for (auto& a : kokkos) kargv.push_back(a.data());
    int kargc = int(kargv.size());
    kargv.push_back(nullptr);
    Kokkos::ScopeGuard guard(kargc, kargv.data());
    return run(options);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shoal: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace shoal
