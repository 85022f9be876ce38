// shoal.Simulation: a school stepped in this process, on whichever backend was asked for.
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
#include "shoal/config/config_file.hpp"  // not config.hpp: toml++, which nvcc cannot parse
#include "shoal/run/run_options.hpp"
#include "shoal/io/output_file.hpp"
#include "shoal/run/run.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/core/text.hpp"
#include "shoal/io/trajectory.hpp"
#include "shoal/core/usage_error.hpp"
#include "shoal/core/version.hpp"

#include "bindings.hpp"

namespace shoal::python {

namespace {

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
      // A file from before the record takes the defaults, as `shoal run --restart` does.
      if (info.flow.empty()) {
        const bool fmm = FlowMethod::named("auto", default_flow_tolerance).uses_fmm(info.N);
        info.flow = fmm ? "fmm" : "direct";
      }
      if (info.flow_tol <= 0) info.flow_tol = default_flow_tolerance;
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


}  // namespace

void export_simulation(py::module_& m) {
  // The keywords' defaults are shoal run's (flow_tol: shoal::default_flow_tolerance).
  static const std::string doc = R"(A school stepped in this process.

Simulation(N=1000, Ia=9, In=0.5, If=0.01, gamma=1, dt=0.01, seed=1, flow="auto",
flow_tol=)" + exact(default_flow_tolerance) + R"(, delaunay="repair", overlap="auto",
backend="default", flow_switch_distance=0, initial_headings="random"): the keys, ranges and
messages of `shoal run` (ValueError, TypeError); the initial disc of that run. x, y and theta are
numpy views of the simulation's memory on the host backends, valid while it lives.)";
  py::class_<PySimulation>(m, "Simulation", doc.c_str())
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


void release_simulations() {
  for (PySimulation* s : live()) s->release();
}

}  // namespace shoal::python
