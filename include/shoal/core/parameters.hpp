#pragma once
/// \brief The model's parameters (MODEL.md §1), with the paper's defaults.
namespace shoal {

struct ModelParameters {
  double I_a = 9.0;     // alignment intensity
  double I_n = 0.5;     // rotational noise intensity
  double I_f = 0.01;    // dipole intensity
  double gamma = 1.0;   // frontal bias of the visual weight, in [0, 1]
  double dt = 0.01;     // time step
  // H of the flow's short-distance switch (kernels/flow_switch.hpp), an option beyond the paper;
  // 0: off, the model as written.
  double flow_switch_distance = 0.0;
};

/// The FMM's tolerance where none is asked for (`--flow-tol`'s default), one constant for the
/// command line, the library and the benchmarks, set by the physics: studies/fmm-tolerance.toml
/// (read by scripts/paper/fmm_tolerance.py; docs/performance.md) finds runs at 1e-4, 1e-6 and
/// 1e-8 indistinguishable from the direct sum's at N = 1000 and 3000, so the default is the
/// loosest of them made 100 times finer. A file records its run's tolerance, which a restart keeps.
constexpr double default_flow_tolerance = 1e-6;

}  // namespace shoal
