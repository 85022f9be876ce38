// shoal._core: the compiled core under the Python package shoal (python/shoal/__init__.py
// re-exports it). One export_* function per part: the options (keyword arguments read through the
// commands' option model), the Simulation, run and analyze, the analyses on arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <Kokkos_Core.hpp>

#include "shoal/analyze/analyze.hpp"
#include "shoal/analysis/correlation.hpp"
#include "shoal/analysis/hdbscan.hpp"
#include "shoal/analysis/school_measures.hpp"
#include "shoal/analysis/time_series.hpp"
#include "shoal/neighbours/delaunay.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/analyze/analyze_options.hpp"
#include "shoal/config/config.hpp"
#include "shoal/run/run_options.hpp"
#include "shoal/io/output_file.hpp"
#include "shoal/run/run.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/io/trajectory.hpp"
#include "shoal/core/usage_error.hpp"
#include "shoal/core/version.hpp"

namespace py = pybind11;

namespace shoal::python {

namespace {

// ---- Options: keyword arguments through the commands' option model ---------------------------

/// A keyword's option key: save_every -> save-every (the flags' and config keys' spelling).
/// A trailing _ is Python's way round a keyword: from_ -> from.
std::string key_of(const std::string& keyword) {
  std::string key = keyword;
  if (key.size() > 1 && key.back() == '_') key.pop_back();
  for (char& c : key)
    if (c == '_') c = '-';
  return key;
}

/// A Python value as the option's kind, or TypeError with the command line's wording.
options::Value value_of(const options::Spec& spec, const py::handle& value,
                        const std::string& subject) {
  const std::string got = py::str(py::repr(value));
  const bool is_bool = py::isinstance<py::bool_>(value);
  const bool is_int = py::isinstance<py::int_>(value) && !is_bool;
  switch (spec.kind) {
    case options::Kind::integer: {
      if (!is_int) throw py::type_error(subject + " must be an integer (got " + got + ")");
      int overflow = 0;
      const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
      if (overflow != 0) {
        const std::string range = spec.range.text(spec.kind);
        throw UsageError(subject + " must be " + (range.empty() ? "a 64-bit integer" : range) +
                         " (got " + got + ")");
      }
      return std::int64_t(v);
    }
    case options::Kind::real:
      if (!is_int && !py::isinstance<py::float_>(value))
        throw py::type_error(subject + " must be a number (got " + got + ")");
      return value.cast<double>();
    case options::Kind::boolean:
      if (!is_bool) throw py::type_error(subject + " must be true or false (got " + got + ")");
      return value.cast<bool>();
    case options::Kind::text:
      if (py::isinstance<py::str>(value)) return value.cast<std::string>();
      if (py::isinstance(value, py::module_::import("os").attr("PathLike")))
        return py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
      throw py::type_error(subject + " must be a string (got " + got + ")");
  }
  return {};
}

/// Sets the keyword arguments on o as the command line sets its flags: the same keys, checks and
/// messages (an unknown key: "unknown option --n; did you mean --N? (shoal run --help)").
/// `allowed`, where not empty, limits the keys (Simulation takes the model's alone).
template <class O>
void apply_keywords(const std::vector<options::Option<O>>& list, const py::dict& keywords,
                    const std::string& command, O& o, std::set<std::string>* given,
                    const std::set<std::string>& allowed = {}) {
  std::vector<options::Spec> specs = options::specs_of(list);
  if (!allowed.empty()) {
    std::vector<options::Spec> kept;
    for (const options::Spec& s : specs)
      if (allowed.count(s.key)) kept.push_back(s);
    specs = kept;
  }
  std::set<std::string> seen;
  std::vector<options::Assignment> assignments;
  for (const auto& [name, value] : keywords) {
    const std::string keyword = py::str(name);
    std::string key = key_of(keyword), as_given = key;
    // An option's alias as it is spelt (I_a for Ia), which key_of would make I-a.
    for (const options::Option<O>& option : list)
      if (option.spec.named(keyword) && keyword != option.spec.key) {
        key = option.spec.key;
        as_given = keyword;
      }
    std::size_t index = list.size();
    for (std::size_t i = 0; i < list.size(); ++i)
      if (list[i].spec.key == key && list[i].spec.flag != options::Flag::positional &&
          (allowed.empty() || allowed.count(key)))
        index = i;
    // An unknown key: the command line's own message, with its nearest known option.
    if (index == list.size()) {
      options::parse_command_line(specs, {"--" + key}, command);
      throw UsageError("unknown option --" + key + " (" + command + " --help)");
    }
    const options::Spec& spec = list[index].spec;
    const std::string subject = "--" + as_given;
    if (!seen.insert(key).second) throw UsageError(subject + " given twice");
    // --no-clusters is clusters = false, as in a config file.
    const options::Value v = value_of(spec, value, subject);
    options::check(spec, v, subject);
    assignments.push_back({index, v, subject});
  }
  options::apply(list, assignments, o, given);
}

/// A str or os.PathLike as a path.
std::string path_of(const py::handle& value, const std::string& subject) {
  return std::get<std::string>(value_of(options::Spec{"path", options::Kind::text, ""}, value, subject));
}

const std::set<std::string> simulation_keys{"N", "Ia", "In", "If", "gamma", "dt", "seed",
                                            "flow", "flow-tol", "delaunay", "overlap", "backend",
                                            "sort-every", "flow-switch-distance",
                                            "initial-headings"};

/// A keyword of `shoal run` that a Simulation does not take (it steps as asked and writes on
/// request): ValueError naming the keyword and what does its work, rather than the command
/// line's nearest option.
void refuse_run_keywords(const py::kwargs& keywords) {
  for (const auto& [name, value] : keywords) {
    const std::string keyword = py::str(name), key = key_of(keyword);
    if (simulation_keys.count(key)) continue;
    bool run_option = false;
    for (const auto& option : run_options()) run_option = run_option || option.spec.key == key;
    if (!run_option) continue;  // an unknown key: the command line's message
    const std::string head = "shoal.Simulation takes no " + keyword + " (an option of shoal.run, "
                             "which writes a whole run to a file): ";
    if (key == "T") {
      // The steps that T stands for, at the dt given (or the default).
      auto number = [](const py::handle& v) {
        const bool is_number = !py::isinstance<py::bool_>(v) &&
                               (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v));
        return is_number ? v.cast<double>() : std::nan("");
      };
      const double T = number(value);
      const double dt = keywords.contains("dt") ? number(keywords["dt"]) : RunOptions{}.params.dt;
      const std::string steps =
          T > 0 && dt > 0 && T / dt < 1e15
              ? "sim.step(" + std::to_string(std::llround(T / dt)) + ") for T = " +
                    options::exact(T) + " at dt = " + options::exact(dt)
              : "sim.step(k), k = T / dt";
      throw UsageError(head + "a Simulation advances by steps, " + steps +
                       "; or shoal.run(T=..., out=...)");
    }
    if (key == "out" || key == "overwrite" || key == "save-every" || key == "checkpoint-every")
      throw UsageError(head + "sim.write(path, overwrite=..., save_every=...) writes a "
                       "Simulation's state as a trajectory");
    if (key == "restart")
      throw UsageError(head + "shoal.Simulation.restart(path) reopens a trajectory at its last "
                       "checkpoint");
    if (key == "init")
      throw UsageError(head + "shoal.run(init=..., ...) starts a run from a trajectory's last "
                       "frame; shoal.Simulation.restart(path) reopens one at its checkpoint");
    throw UsageError(head + "shoal.run(" + keyword + "=...) takes it");
  }
}

// ---- Kokkos: once per process -------------------------------------------------------------------

void initialize_kokkos() {
  if (Kokkos::is_initialized()) return;
  // As the command does (KokkosSession): state the binding in force, so Kokkos does not warn.
  if (std::getenv("OMP_PROC_BIND") == nullptr)
    setenv("OMP_PROC_BIND", std::getenv("OMP_PLACES") ? "true" : "false", 0);
  Kokkos::initialize();
}

// ---- The Simulation ----------------------------------------------------------------------------

/// A Simulation on whichever backend was asked for, behind one interface.
struct AnySimulation {
  virtual ~AnySimulation() = default;
  virtual void step() = 0;
  virtual HostState state() const = 0;
  virtual std::vector<std::int64_t> order() const = 0;
  virtual double polarization() const = 0;
  virtual std::int64_t step_count() const = 0;
  virtual double time() const = 0;
  virtual bool uses_fmm() const = 0;
  /// The host address of x, y, theta; null where the memory is a device's, or where the swimmers
  /// are re-sorted into spatial order (the views would not be by swimmer).
  virtual const double* host_data(int which) const = 0;
};

template <class ExecutionSpace>
struct SimulationOn final : AnySimulation {
  Simulation<ExecutionSpace> sim;
  template <class... A>
  explicit SimulationOn(A&&... a) : sim(ExecutionSpace(), std::forward<A>(a)...) {}
  void step() override { sim.step(); }
  HostState state() const override { return sim.state(); }
  std::vector<std::int64_t> order() const override { return sim.order(); }
  double polarization() const override { return sim.polarization(); }
  std::int64_t step_count() const override { return sim.step_count(); }
  double time() const override { return sim.time(); }
  bool uses_fmm() const override { return sim.uses_fmm(); }
  const double* host_data(int which) const override {
    using MS = typename ExecutionSpace::memory_space;
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MS>::accessible) {
      if (sim.sort_every() > 0) return nullptr;
      return which == 0 ? sim.x().data() : which == 1 ? sim.y().data() : sim.theta().data();
    } else {
      return nullptr;
    }
  }
};

std::unique_ptr<AnySimulation> make_simulation(const std::string& backend, const RunInfo& info,
                                               const HostState& initial,
                                               const std::string& overlap,
                                               const std::vector<std::int64_t>& order) {
  const FlowMethod flow = FlowMethod::named(info.flow, info.flow_tol);
  const DelaunayMethod delaunay =
      info.delaunay == "rebuild" ? DelaunayMethod::rebuild : DelaunayMethod::repair;
  const Overlap o = overlap == "on" ? Overlap::on : overlap == "off" ? Overlap::off
                                                                      : Overlap::automatic;
  auto make = [&](auto space) -> std::unique_ptr<AnySimulation> {
    using ES = decltype(space);
    auto made = std::make_unique<SimulationOn<ES>>(info.params, info.seed, initial, flow, delaunay,
                                                   o, info.sort_every);
    made->sim.set_order(order);
    return made;
  };
  if (backend == "default") return make(Kokkos::DefaultExecutionSpace());
#ifdef KOKKOS_ENABLE_SERIAL
  if (backend == "serial") return make(Kokkos::Serial());
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  if (backend == "openmp") return make(Kokkos::OpenMP());
#endif
#ifdef KOKKOS_ENABLE_CUDA
  if (backend == "cuda") return make(Kokkos::Cuda());
#endif
  throw UsageError("this shoal was built without the " + backend + " backend (" +
                   kokkos_configuration() + ")");
}

class PySimulation;
/// The live simulations, released before Kokkos is finalised at exit.
std::set<PySimulation*>& live() {
  static std::set<PySimulation*> set;
  return set;
}

/// \brief shoal.Simulation: a school stepped in this process, its state as numpy views.
class PySimulation {
 public:
  PySimulation(RunInfo info, const HostState& initial, std::string backend, std::string overlap,
               const std::vector<std::int64_t>& order = {})
      : info_(std::move(info)), backend_(std::move(backend)), overlap_(std::move(overlap)) {
    const std::string problem = check_initial_state(initial);
    if (!problem.empty()) throw UsageError(problem);
    sim_ = make_simulation(backend_, info_, initial, overlap_, order);
    live().insert(this);
  }
  ~PySimulation() { live().erase(this); }
  void release() { sim_.reset(); }

  static std::unique_ptr<PySimulation> create(const py::kwargs& keywords) {
    initialize_kokkos();
    refuse_run_keywords(keywords);
    RunOptions o;
    apply_keywords(run_options(), keywords, "shoal run", o, &o.given, simulation_keys);
    RunInfo info;
    info.N = o.N;
    info.params = o.params;
    info.seed = o.seed;
    info.seed_origin = o.was_given("seed") ? "given" : "default";
    info.flow = FlowMethod::named(o.flow, o.flow_tol).uses_fmm(o.N) ? "fmm" : "direct";
    info.flow_tol = o.flow_tol;
    info.delaunay = o.delaunay;
    info.sort_every = sort_every_for(o.sort_every, o.N);
    info.initial_headings = o.initial_headings;
    info.shoal_version = version();
    HostState initial = disk_initial_state(o.N, o.seed, o.initial_headings == "aligned");
    return std::make_unique<PySimulation>(std::move(info), initial, o.backend, o.overlap);
  }

  /// From a trajectory's last checkpoint, as `shoal run --restart` starts.
  static std::unique_ptr<PySimulation> restart(const py::object& where,
                                               const std::string& backend) {
    initialize_kokkos();
    const std::string path = path_of(where, "path");
    if (!std::filesystem::exists(path))
      throw UsageError("restart file '" + path + "' does not exist");
    try {
      RunInfo info = read_run_info(path);
      if (info.flow.empty()) info.flow = FlowMethod::named("auto", 1e-10).uses_fmm(info.N) ? "fmm" : "direct";
      if (info.flow_tol <= 0) info.flow_tol = 1e-10;
      const Checkpoint checkpoint = read_checkpoint(path);
      return std::make_unique<PySimulation>(std::move(info), checkpoint.state, backend, "auto",
                                            checkpoint.order);
    } catch (const TrajectoryError& e) {
      throw UsageError(e.what());
    }
  }

  AnySimulation& sim() const {
    if (!sim_) throw std::runtime_error("the simulation was released (Kokkos is finalised)");
    return *sim_;
  }

  /// k steps with the GIL released; between steps the GIL is taken back to look for signals, so
  /// that Ctrl-C raises KeyboardInterrupt after a whole step (HOOMD's System::run).
  void step(std::int64_t k) {
    if (k < 0) throw UsageError("step count must be at least 0 (got " + std::to_string(k) + ")");
    AnySimulation& s = sim();
    py::gil_scoped_release release;
    for (std::int64_t i = 0; i < k; ++i) {
      s.step();
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }

  /// x, y or theta: a view of the simulation's own memory on the host backends (read-only: the
  /// step keeps cos and sin of theta beside it), a copy from a device.
  py::array array(int which, py::object self) const {
    const std::size_t n = std::size_t(info_.N);
    if (const double* p = sim().host_data(which)) {
      py::array a(py::dtype::of<double>(), {n}, {sizeof(double)}, p, self);
      a.attr("setflags")(py::arg("write") = false);
      return a;
    }
    const HostState s = sim().state();
    const std::vector<double>& v = which == 0 ? s.x : which == 1 ? s.y : s.theta;
    return py::array_t<double>(py::ssize_t(n), v.data());
  }

  /// A trajectory whose frame 0 (and checkpoint) is the current state, that `shoal run
  /// --restart` continues and shoal.Simulation.restart reopens.
  void write(const py::object& where, bool overwrite, std::int64_t save_every) const {
    const std::string path = path_of(where, "path");
    check_output_path(path, "path");
    if (std::filesystem::exists(path) && !overwrite)
      throw UsageError("output file '" + path + "' exists; pass overwrite=True to replace it");
    if (save_every < 1)
      throw UsageError("--save-every must be at least 1 (got " + std::to_string(save_every) + ")");
    RunInfo info = info_;
    info.save_every = info.checkpoint_every = save_every;
    info.T = sim().time();
    create_trajectory(path, info, sim().state(), sim().polarization(), overwrite, sim().order());
  }

  const RunInfo& info() const { return info_; }
  const std::string& backend() const { return backend_; }

 private:
  RunInfo info_;
  std::string backend_, overlap_;
  std::unique_ptr<AnySimulation> sim_;
};

void export_simulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", R"(A school stepped in this process.

Simulation(N=1000, Ia=9, In=0.5, If=0.01, gamma=1, dt=0.01, seed=1, flow="auto",
flow_tol=1e-10, delaunay="repair", overlap="auto", backend="default",
flow_switch_distance=0, initial_headings="random"): the keys, ranges and
messages of `shoal run` (ValueError, TypeError); the initial disc of that run. x, y and theta are
numpy views of the simulation's memory on the host backends, valid while it lives.)")
      .def(py::init(&PySimulation::create))
      .def("step", &PySimulation::step, py::arg("k") = 1,
           "advance k steps (the GIL released; Ctrl-C raises KeyboardInterrupt between steps)")
      .def_property_readonly("x", [](py::object self) { return self.cast<PySimulation&>().array(0, self); })
      .def_property_readonly("y", [](py::object self) { return self.cast<PySimulation&>().array(1, self); })
      .def_property_readonly("theta", [](py::object self) { return self.cast<PySimulation&>().array(2, self); })
      .def_property_readonly("time", [](const PySimulation& s) { return s.sim().time(); })
      .def_property_readonly("step_count", [](const PySimulation& s) { return s.sim().step_count(); })
      .def_property_readonly("P", [](const PySimulation& s) { return s.sim().polarization(); },
                             "the polarization |sum_i p_i| / N")
      .def_property_readonly("N", [](const PySimulation& s) { return s.info().N; })
      .def_property_readonly("seed", [](const PySimulation& s) { return s.info().seed; })
      .def_property_readonly("flow", [](const PySimulation& s) { return s.info().flow; })
      .def_property_readonly("backend", &PySimulation::backend)
      .def("write", &PySimulation::write, py::arg("path"), py::kw_only(),
           py::arg("overwrite") = false, py::arg("save_every") = 100,
           "write a trajectory whose first frame and checkpoint are the current state")
      .def_static("restart", &PySimulation::restart, py::arg("path"), py::kw_only(),
                  py::arg("backend") = "default",
                  "the simulation at a trajectory's last checkpoint");
}

// ---- shoal.run and shoal.analyze -----------------------------------------------------------------

/// A `config` keyword reads the file's table first, as --config does; the others win.
std::string take_config(py::dict& keywords) {
  if (!keywords.contains("config")) return "";
  const py::object value = keywords["config"];
  PyDict_DelItemString(keywords.ptr(), "config");
  options::Spec spec{"config", options::Kind::text, ""};
  return std::get<std::string>(value_of(spec, value, "--config"));
}

/// Raises KeyboardInterrupt for a command stopped by Ctrl-C or SIGTERM (its files are as the
/// command leaves them).
void raise_if_stopped(int status) {
  if (status == 130 || status == 143) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
}

py::dict run_keywords(py::kwargs kw) {
  initialize_kokkos();
  py::dict keywords(kw);
  RunOptions o;
  const std::string file = take_config(keywords);
  if (!file.empty()) apply_run_table(read_config_file(file).run, "config file '" + file + "'", o);
  apply_keywords(run_options(), keywords, "shoal run", o, &o.given);
  validate_options(o);
  RunSummary s;
  {
    py::gil_scoped_release release;  // run() takes Ctrl-C itself: it checkpoints and returns
    shoal::run(o, &s);
  }
  raise_if_stopped(s.status);
  if (s.status != 0) throw std::runtime_error("the run stopped with status " + std::to_string(s.status) + " (its message is above); '" + s.path + "' keeps its frames");
  py::dict d;
  d["status"] = s.status;
  d["path"] = s.path;
  d["restart"] = s.restart;
  d["N"] = s.N;
  d["steps"] = s.steps;
  d["frames"] = s.frames;
  d["time"] = s.time;
  d["mean_polarization"] = s.mean_polarization;  // over every frame of the run
  // As shoal analyze's summary (and summary.csv) name it: the mean over the last 80 % of the
  // frames, what an analysis of the file with its defaults gives.
  const analysis::WindowStatistics last80 =
      analysis::last_fraction_statistics(read_polarization(s.path, s.frames), 0.8);
  d["polarization_mean_last80"] = last80.mean;
  d["polarization_std_last80"] = last80.std;
  d["flow"] = s.flow;
  d["wall_s"] = s.wall_s;
  d["ms_per_step"] = s.ms_per_step;
  return d;
}

py::object analyze_keywords(py::object path, py::kwargs kw) {
  initialize_kokkos();
  py::dict keywords(kw);
  analysis::AnalyzeOptions o;
  const std::string file = take_config(keywords);
  if (!file.empty())
    apply_analyze_table(read_config_file(file).analyze, "config file '" + file + "'", o);
  apply_keywords(analyze_options(), keywords, "shoal analyze", o, nullptr);
  o.input = path_of(path, "RUN.h5");
  validate_analyze_options(o);
  int status = 0;
  {
    py::gil_scoped_release release;
    status = analysis::analyze(o);
  }
  raise_if_stopped(status);
  const std::string json = o.json.empty() ? analysis::default_summary_path(o.input) : o.json;
  std::ifstream in(json);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return py::module_::import("json").attr("loads")(text);
}

void export_commands(py::module_& m) {
  m.def("run", &run_keywords, R"(shoal run with keyword arguments: shoal.run(N=1000, T=10, out="a.h5",
save_every=100, overwrite=True, ...). The keys, ranges and messages of the command line (ValueError,
TypeError; `config` reads a file as --config does); the same file bit for bit. Returns the summary
of its final line as a dict: mean_polarization is P over every frame of the run (the line's "mean
P"); polarization_mean_last80 and polarization_std_last80 are over the last 80 % of its frames, as
shoal analyze's summary and a study's summary.csv have them. Ctrl-C checkpoints and raises
KeyboardInterrupt.)");
  m.def("analyze", &analyze_keywords, py::arg("path"), R"(shoal analyze RUN.h5 with keyword arguments
(from_, every, no clusters: clusters=False, ...); writes RUN.analysis.h5 and RUN.summary.json
and returns the summary as a dict.)");
}

// ---- The analyses on arrays --------------------------------------------------------------------

std::vector<double> to_vector(const py::handle& a, const char* name) {
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!array || array.ndim() != 1)
    throw py::type_error(std::string(name) + " must be a one-dimensional array of numbers");
  return std::vector<double>(array.data(), array.data() + array.size());
}

void same_length(const std::vector<double>& a, const std::vector<double>& b, const char* an,
                 const char* bn) {
  if (a.size() != b.size())
    throw UsageError(std::string(an) + " and " + bn + " differ in length (" +
                     std::to_string(a.size()) + " and " + std::to_string(b.size()) + ")");
}

template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  return py::array_t<T>(py::ssize_t(v.size()), v.data());
}

void export_analysis(py::module_& m) {
  m.def(
      "hdbscan",
      [](py::handle x, py::handle y, int min_cluster_size, int min_samples,
         bool allow_single_cluster) {
        initialize_kokkos();
        const std::vector<double> vx = to_vector(x, "x"), vy = to_vector(y, "y");
        same_length(vx, vy, "x", "y");
        // shoal analyze's checks and messages.
        for (const auto& option : analyze_options()) {
          if (option.spec.key == "min-cluster-size")
            options::check(option.spec, std::int64_t(min_cluster_size), "--min-cluster-size");
          if (option.spec.key == "min-samples")
            options::check(option.spec, std::int64_t(min_samples), "--min-samples");
        }
        analysis::Clustering c;
        {
          py::gil_scoped_release release;
          c = analysis::hdbscan(vx, vy, {min_cluster_size, min_samples, allow_single_cluster});
        }
        return to_array(c.labels);
      },
      py::arg("x"), py::arg("y"), py::kw_only(), py::arg("min_cluster_size") = 5,
      py::arg("min_samples") = 0, py::arg("allow_single_cluster") = true,
      "HDBSCAN labels of 2D points (-1: noise), as shoal analyze's /clusters/labels");

  m.def(
      "correlation",
      [](py::handle x, py::handle y, py::handle ax, py::object ay, double bin_width, double max_r,
         bool subtract_mean) {
        initialize_kokkos();
        const std::vector<double> vx = to_vector(x, "x"), vy = to_vector(y, "y");
        std::vector<double> vax = to_vector(ax, "ax");
        std::vector<double> vay = ay.is_none() ? std::vector<double>{} : to_vector(ay, "ay");
        same_length(vx, vy, "x", "y");
        same_length(vx, vax, "x", "ax");
        if (!vay.empty()) same_length(vx, vay, "x", "ay");
        if (!(bin_width > 0 && std::isfinite(bin_width)))
          throw UsageError("--corr-bin-width must be positive (got " + options::exact(bin_width) + ")");
        if (!(max_r > 0 && std::isfinite(max_r)))
          throw UsageError("max_r must be positive (got " + options::exact(max_r) + ")");
        // The fluctuations about the mean, summed in order as shoal analyze sums them (so that
        // the velocities of a frame give its /correlation/velocity to the bit).
        auto subtract = [](std::vector<double>& v) {
          double mean = 0;
          for (const double a : v) mean += a;
          mean /= double(v.size());
          for (double& a : v) a -= mean;
        };
        if (subtract_mean && !vax.empty()) {
          subtract(vax);
          if (!vay.empty()) subtract(vay);
        }
        analysis::Correlation c;
        {
          py::gil_scoped_release release;
          c = analysis::correlation_function(vx, vy, vax, vay, bin_width, max_r);
        }
        py::dict d;
        d["r"] = to_array(c.r);
        d["c"] = to_array(c.c);
        d["pairs"] = to_array(c.pairs);
        d["zero_crossing"] = analysis::zero_crossing(c);
        d["exponential_length"] = analysis::exponential_fit(c).length;
        // The analysis's names: xi is the zero crossing where it means something (the
        // analysis's correlation_length: NaN and why where too few pairs make it), xi_speed the
        // exponential length, which the analysis takes of the speed's C(r), a scalar field.
        const analysis::CorrelationLength length = analysis::correlation_length(c);
        d["xi"] = length.xi;
        d["xi_reason"] = length.reason;
        if (vay.empty()) d["xi_speed"] = d["exponential_length"];
        return d;
      },
      py::arg("x"), py::arg("y"), py::arg("ax"), py::arg("ay") = py::none(), py::kw_only(),
      py::arg("bin_width") = 0.5, py::arg("max_r"), py::arg("subtract_mean") = true,
      R"(C(r) of the field (ax, ay), or of the scalar field ax, at (x, y), as shoal analyze
defines and bins it: of the fluctuations about the field's mean (subtract_mean=False: of the
field as given). The velocities v = p + U of a frame give its /correlation/velocity, their
magnitudes (the speeds) its /correlation/speed. Returns r (bin centres), c, pairs per bin,
zero_crossing and exponential_length (the exponential fit's length), and the analysis's
values under its names: xi (the zero crossing where the bins it is interpolated from hold enough
pairs, else NaN, with xi_reason saying why; "" where xi is finite) and, for a scalar field,
xi_speed (the exponential length).)");

  m.def(
      "neighbour_distances",
      [](py::handle x, py::handle y) {
        initialize_kokkos();
        const std::vector<double> vx = to_vector(x, "x"), vy = to_vector(y, "y");
        same_length(vx, vy, "x", "y");
        analysis::PerFishDistances per;
        analysis::NeighbourDistances mean;
        {
          py::gil_scoped_release release;
          Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged> hx(vx.data(), vx.size()),
              hy(vy.data(), vy.size());
          DelaunayNeighbours delaunay(DelaunayMethod::rebuild);
          NeighbourGraph<Kokkos::HostSpace> graph;
          try {
            delaunay.build(hx, hy, graph, NeighbourEdges::voronoi);
          } catch (const std::exception& e) {  // coincident or non-finite points
            throw UsageError(std::string("the points cannot be triangulated: ") + e.what());
          }
          mean = analysis::neighbour_distances(vx, vy, graph);
          per = analysis::per_fish_neighbour_distances(vx, vy, graph);
        }
        py::dict d;
        d["nnd"] = mean.nnd;
        d["vnd"] = mean.vnd;
        d["second_shell"] = mean.second_shell;
        d["vnd_second_shell"] = mean.second_shell;  // the analysis's name
        d["nnd_per_fish"] = to_array(per.nnd);
        d["vnd_per_fish"] = to_array(per.vnd);
        d["second_shell_per_fish"] = to_array(per.second_shell);
        d["vnd_second_shell_per_fish"] = to_array(per.second_shell);
        return d;
      },
      py::arg("x"), py::arg("y"),
      "NND, VND and second-shell VND over the strict Voronoi neighbours, as shoal analyze's "
      "/series/nnd, vnd, vnd_second_shell (means: nnd, vnd, vnd_second_shell, the last also "
      "as second_shell) and per fish (nnd_per_fish, ...)");

  m.attr("STRAY_FACTOR") = analysis::stray_factor;
  m.def(
      "strays_of",
      [](py::handle x, py::handle y) {
        const std::vector<double> vx = to_vector(x, "x"), vy = to_vector(y, "y");
        same_length(vx, vy, "x", "y");
        const std::vector<std::uint8_t> stray = analysis::strays_of(vx, vy);
        py::array_t<bool> mask(py::ssize_t(stray.size()));
        for (std::size_t i = 0; i < stray.size(); ++i) mask.mutable_data()[i] = stray[i] != 0;
        return mask;
      },
      py::arg("x"), py::arg("y"),
      "Which fish are strays (a boolean mask): farther from the school's median position than "
      "STRAY_FACTOR times the distance within which all but max(2, N/100) of them lie (at least "
      "1), the rule by which shoal analyze bins C(r) and shoal.framing frames a view");
}

}  // namespace

}  // namespace shoal::python

PYBIND11_MODULE(_core, m) {
  using namespace shoal;
  using namespace shoal::python;
  m.doc() = "shoal's compiled core: Simulation, run, analyze and the analyses on arrays";
  // Bad arguments are ValueError with the command line's message; a state that turns non-finite
  // or swimmers that coincide are the model's failures (FloatingPointError, RuntimeError).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const NonFiniteState& e) {
      PyErr_SetString(PyExc_FloatingPointError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  // Kokkos starts at the first call that needs it (initialize_kokkos), not at import: shoal.plot
  // and shoal.movie call strays_of, which needs none. Finalised at exit, the simulations still alive released first (their Views must go before).
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    for (PySimulation* s : live()) s->release();
    if (Kokkos::is_initialized()) Kokkos::finalize();
  }));
  m.attr("__version__") = version();
  m.attr("kokkos") = kokkos_configuration();
  export_simulation(m);
  export_commands(m);
  export_analysis(m);
}
