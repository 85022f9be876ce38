#include "shoal/run/run_options.hpp"

#include <cmath>
#include <stdexcept>

#include "kernels/fmm.hpp"
#include "shoal/core/simulation.hpp"

namespace shoal {

using options::between;
using options::Flag;
using options::Option;
using options::positive;
using options::Spec;

namespace {

constexpr std::int64_t max_swimmers = 2147483647;  // fish are indexed by int in places
constexpr std::int64_t max_seed = 9223372036854775807;  // a TOML integer holds every seed

std::vector<Option<RunOptions>> describe() {
  using O = RunOptions;
  using P = ModelParameters;
  const std::string crossover = std::to_string(fmm_auto_crossover);
  return {
      field(Spec{"N", {}, "number of swimmers"}.within(between(1, max_swimmers)), &O::N),
      field(Spec{"Ia", {}, "alignment intensity I_a"}
                .with_units("1/time")
                .within(options::at_least(0))
                .also("I_a"),
            &O::params, &P::I_a),
      field(Spec{"In", {}, "rotational noise intensity I_n"}
                .with_units("1/sqrt(time)")
                .within(options::at_least(0))
                .also("I_n"),
            &O::params, &P::I_n),
      field(Spec{"If", {}, "dipole intensity I_f"}
                .with_units("length^3/time")
                .within(options::at_least(0))
                .also("I_f"),
            &O::params, &P::I_f),
      field(Spec{"gamma", {}, "frontal bias of the visual weight"}.within(between(0, 1)),
            &O::params, &P::gamma),
      // A step beyond the time a swimmer takes to cross the mean spacing (1 at density 1,
      // speed 1) integrates nothing of the model.
      field(Spec{"dt", {}, "time step"}.with_units("time").within({0, 1, true, false}), &O::params,
            &P::dt),
      field(Spec{"T", {}, "final time, a multiple of --dt"}.with_units("time").within(positive()),
            &O::T),
      field(Spec{"seed", {}, "seed of the initial condition and the noise"}.within(
                between(0, double(max_seed))),
            &O::seed),
      field(Spec{"initial-headings", {},
                 "headings of the disc's start: random (uniform) or aligned (all 0); the same "
                 "positions either way"}
                .one_of({"random", "aligned"}),
            &O::initial_headings),
      field(Spec{"init", {}, "start from the last frame of this trajectory file"}
                .shown_as("FILE")
                .a_file(),
            &O::init, std::optional<std::string>("")),
      field(Spec{"out", {}, "trajectory file to write"}.shown_as("FILE").a_file(), &O::out),
      field(Spec{"overwrite", {}, "replace an existing --out file"}.as(Flag::set_true),
            &O::overwrite),
      field(Spec{"save-every", {}, "steps between saved frames"}.within(options::at_least(1)),
            &O::save_every),
      field(Spec{"checkpoint-every", {}, "steps between checkpoints"}
                .within(options::at_least(1))
                .unless_set("at every saved frame"),
            &O::checkpoint_every, std::optional<std::int64_t>(0)),
      field(Spec{"restart", {}, "continue the run in this file up to --T"}
                .shown_as("FILE")
                .a_file(),
            &O::restart, std::optional<std::string>("")),
      field(Spec{"backend", {}, "execution space"}.one_of({"default", "serial", "openmp", "cuda"}),
            &O::backend),
      field(Spec{"delaunay", {},
                 "neighbours of a step: the last step's triangulation repaired, or rebuilt; the "
                 "same run either way"}
                .one_of({"repair", "rebuild"}),
            &O::delaunay),
      field(Spec{"flow", {},
                 "flow sum: direct, fast multipole, or auto (direct below " + crossover +
                     " swimmers)"}
                .one_of({"direct", "fmm", "auto"}),
            &O::flow),
      field(Spec{"flow-tol", {},
                 "the FMM's error in each swimmer's U and w', relative to the size of its terms "
                 "(the sum of |c_j| / r^2, of 2 |c_j| / r^3)"}
                .within({0, 1, true, true}),
            &O::flow_tol),
      field(Spec{"flow-switch-distance", {},
                 "H of the flow's short-distance switch: U and Omega of a swimmer times "
                 "1 / (1 + exp(10 (H - d) / H)), d the distance to its nearest neighbour; 0: off, "
                 "the model as written"}
                .with_units("length")
                .within(options::at_least(0)),
            &O::params, &P::flow_switch_distance),
      field(Spec{"overlap", {},
                 "find the neighbours while the flow is summed: auto (on a GPU, off on CPUs); "
                 "the same run either way"}
                .one_of({"auto", "on", "off"}),
            &O::overlap),
      field(Spec{"sort-every", {},
                 "steps between re-sorts of the swimmers into spatial (Morton) order, 0: never; "
                 "the same physics, summed in another order (other rounding)"}
                .with_units("steps")
                .within(options::at_least(0))
                .unless_set("auto: every " + std::to_string(sort_auto_every) + " steps from " +
                            std::to_string(sort_auto_from) + " swimmers, else never"),
            &O::sort_every, std::optional<std::int64_t>(sort_every_automatic)),
      field(Spec{"quiet", {}, "nothing but errors (no progress, no final line)"}.as(Flag::set_true),
            &O::quiet),
      field(Spec{"force-memory", {},
                 "start even where the run's estimated memory exceeds what the machine has "
                 "available (it is refused otherwise, with exit status 2)"}
                .as(Flag::set_true),
            &O::force_memory),
  };
}

}  // namespace

const std::vector<Option<RunOptions>>& run_options() {
  static const std::vector<Option<RunOptions>> list = describe();
  return list;
}

bool RunOptions::was_given(const std::string& key) const {
  for (const Option<RunOptions>& o : run_options())
    if (o.spec.key == key) return given.count(key) > 0;
  throw std::logic_error("RunOptions::was_given: no option '" + key + "'");
}

std::int64_t steps_to_reach(double T, double dt) {
  const double n = T / dt;
  if (!(n <= double(max_steps))) return -1;  // and NaN: no cast out of range
  const double nearest = std::round(n);
  return std::abs(n - nearest) <= 1e-9 * std::max(1.0, n) ? std::int64_t(nearest) : -1;
}

void check_step_count(double T, double dt, const std::string& dt_name) {
  if (!(T / dt <= double(max_steps))) {
    throw UsageError("--T " + exact(T) + " is " + exact(T / dt) + " steps of " + dt_name + " " +
                     exact(dt) + ", more than a run may take (2^53)");
  }
}

void validate_options(const RunOptions& o) {
  options::check_all(run_options(), o);
  if (!o.init.empty() && !o.restart.empty()) {
    throw UsageError("--init and --restart exclude each other");
  }
  // A run from --init takes the file's headings; aligned ones would be silently dropped.
  if (!o.init.empty() && o.initial_headings != "random") {
    throw UsageError("--initial-headings " + o.initial_headings +
                     " sets the headings of the disc's start; a run from --init takes the init "
                     "file's headings");
  }
  // A restart takes dt (and T, unless given) from its file: plan_restart checks them there.
  if (o.restart.empty()) {
    if (o.params.dt > o.T) {
      throw UsageError("--dt " + exact(o.params.dt) + " is larger than --T " + exact(o.T));
    }
    check_step_count(o.T, o.params.dt, "--dt");
    if (steps_to_reach(o.T, o.params.dt) < 0) {
      const double below = std::floor(o.T / o.params.dt) * o.params.dt;
      throw UsageError("--T " + exact(o.T) + " is not a multiple of --dt " + exact(o.params.dt) +
                       " (" + exact(o.T / o.params.dt) + " steps): give --T " + exact(below) +
                       " or " + exact(below + o.params.dt));
    }
  }
  if (fmm_order_for(o.flow_tol, fmm_default_theta(o.flow_tol)) < 0) {
    throw UsageError("--flow-tol " + exact(o.flow_tol) +
                     " is below what the FMM reaches in double precision");
  }
}

}  // namespace shoal
