// `shoal sweep`'s command line, described as every command's is (shoal/options/option.hpp).
#include <iostream>

#include "shoal/options/option.hpp"
#include "shoal/study/sweep.hpp"

namespace shoal::study {

namespace {

using options::Flag;
using options::Spec;
using O = SweepOptions;

const std::vector<options::Option<O>>& sweep_options() {
  static const std::vector<options::Option<O>> list = {
      options::field(Spec{"study", {}, "the study file"}.as(Flag::positional).shown_as("STUDY.toml")
                         .command_line_only(),
                     &O::study),
      options::field(Spec{"out", {}, "output folder"}.shown_as("DIR")
                         .unless_set("the study file's name without .toml, beside it")
                         .command_line_only(),
                     &O::out, std::optional<std::string>("")),
      options::field(Spec{"jobs", {}, "runs at a time"}.within(options::at_least(1))
                         .unless_set("cores / threads per run").command_line_only(),
                     &O::jobs, std::optional<int>(0)),
      options::field(Spec{"threads-per-run", {}, "OpenMP threads of each run"}
                         .within(options::at_least(1)).unless_set("1, or cores / --jobs")
                         .command_line_only(),
                     &O::threads_per_run, std::optional<int>(0)),
      options::field(Spec{"dry-run", {}, "list the runs and their estimated cost; start nothing"}
                         .as(Flag::set_true).command_line_only(),
                     &O::dry_run),
      options::field(Spec{"only", {}, "run only the runs matching KEY=V[,KEY<V,...] (=, !=, <, <=, "
                                      ">, >=; grid=K)"}
                         .shown_as("FILTER").unless_set("every run").command_line_only(),
                     &O::only, std::optional<std::string>("")),
      options::field(Spec{"summary-only", {}, "write the summary over what is complete; run nothing"}
                         .as(Flag::set_true).command_line_only(),
                     &O::summary_only),
      options::field(Spec{"slurm", {}, "write a Slurm job array (DIR/slurm/sweep.sbatch)"}
                         .as(Flag::set_true).command_line_only(),
                     &O::slurm),
      options::field(Spec{"submit", {}, "with --slurm: submit it (sbatch)"}.as(Flag::set_true)
                         .command_line_only(),
                     &O::submit),
      options::field(Spec{"task", {}, "run the Slurm array task with this index"}
                         .within(options::at_least(0)).unless_set("none").command_line_only(),
                     &O::task, std::optional<long>(-1)),
      options::field(Spec{"quiet", {}, "nothing but errors"}.as(Flag::set_true).command_line_only(),
                     &O::quiet),
  };
  return list;
}

}  // namespace

int sweep_command(const std::vector<std::string>& args) {
  const auto& list = sweep_options();
  const options::CommandLine line = options::parse_command_line(options::specs_of(list), args,
                                                                "shoal sweep");
  if (line.help) {
    options::HelpText text{"shoal sweep STUDY.toml [OPTIONS]",
                           "Run a study: every run of its grids (shoal run, then shoal analyze), K "
                           "at a time,\nresumably; then summary.csv, summary.json and table.md.",
                           "Under mpirun the ranks share the runs. A study file: docs/guide/sweep.md."};
    text.kokkos = false;
    std::cout << options::help_of(text, list);
    return 0;
  }
  O o;
  options::apply(list, line.assignments, o);
  if (o.study.empty()) throw UsageError("shoal sweep needs a study file: shoal sweep STUDY.toml");
  return sweep(o);
}

}  // namespace shoal::study
