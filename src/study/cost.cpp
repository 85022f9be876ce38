// The cost model of `shoal sweep --dry-run` and of the sweep's ETA: seconds of one run on one
// thread, fitted to measured runs (perf/sweep-cost.sh; docs/performance.md, "Studies").
#include <algorithm>
#include <cstdio>
#include <queue>
#include <vector>

#include "kernels/fmm.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/io/trajectory.hpp"
#include "shoal/run/memory.hpp"
#include "sweep_internal.hpp"

namespace shoal::study::detail {

namespace {

// Fitted by perf/sweep-cost.sh on this project's 2-core machine (an AMD EPYC, 2026-12-25, nothing
// else running), in CPU seconds of one thread (docs/guide/sweep.md): a step with the direct flow
// sum costs a + c N^2 (the Delaunay repair and the other kernels are a small part of a at these
// sizes), with the FMM N (g + h p^2), p the order its tolerance gets (the M2L pass grows as p^2,
// the near field not at all), without flow (I_f = 0) b N, a frame's output every 100 steps (the
// default) included; a frame's analysis d N + e N^2 / 2 (C(r)'s pairs). Checked against real
// runs of 100, 1,000 and 10^4 fish by perf/sweep-cost.sh --check (docs/performance.md).
constexpr double start_s = 0.04;                   // a run's and an analysis's process start
constexpr double step_fixed_s = 5.8e-5;            // a
constexpr double step_per_pair_s = 7.2e-10;        // c: the direct sum
constexpr double step_per_fish_fmm_s = 7.9e-7;     // g
constexpr double step_per_fish_order2_s = 1.4e-10;  // h
constexpr double step_per_fish_no_flow_s = 1.8e-7; // b: I_f = 0, the flow left out
constexpr double analysis_per_fish_s = 4.9e-6;     // d: hull, Delaunay, HDBSCAN, ...
constexpr double analysis_per_pair_s = 5.4e-9;     // e: C(r)

template <class T>
const T& option(const Run& run, const char* key) {
  const auto it = run.run.find(key);
  if (it != run.run.end()) return std::get<T>(it->second);
  return std::get<T>(run.analyze.at(key));
}

}  // namespace

double estimated_seconds(const Run& run) { return estimated_seconds(run, 0, true); }

double estimated_seconds(const Run& run, std::int64_t steps_done, bool simulate) {
  const double n = double(run.N);
  const std::string& flow = option<std::string>(run, "flow");
  const bool fmm = flow == "fmm" || (flow == "auto" && run.N >= fmm_auto_crossover);
  double step = step_fixed_s + step_per_pair_s * n * n;
  if (option<double>(run, "If") == 0) {
    step = step_per_fish_no_flow_s * n;
  } else if (fmm) {
    const double tol = option<double>(run, "flow-tol");
    const double p = fmm_order_for(tol, fmm_default_theta(tol));
    step = n * (step_per_fish_fmm_s + step_per_fish_order2_s * p * p);
  }
  const auto every = run.analyze.find("every");
  const double analysed =
      double(run.frames) / double(every == run.analyze.end() ? 1 : std::get<std::int64_t>(every->second));
  const bool correlation = option<bool>(run, "correlation");
  const double frame_analysis =
      analysis_per_fish_s * n + (correlation ? analysis_per_pair_s * n * n / 2 : 0.0);
  const double steps_left =
      simulate ? double(std::max<std::int64_t>(0, run.steps - steps_done)) : 0.0;
  return start_s + steps_left * step + analysed * frame_analysis;
}

double estimated_bytes(const Run& run) {
  const double tolerance = option<double>(run, "flow-tol");
  const bool fmm = FlowMethod::named(option<std::string>(run, "flow"), tolerance).uses_fmm(run.N);
  return estimated_run_bytes(run.N, fmm, tolerance);
}

double remaining_seconds(const Run& run, const fs::path& folder) {
  switch (run_state(folder)) {
    case RunState::absent:
      return estimated_seconds(run);
    case RunState::partial:
      // The restart goes on from the file's last checkpoint (at its last frame or after it).
      try {
        return estimated_seconds(run, read_checkpoint((folder / "run.h5").string()).state.step,
                                 true);
      } catch (const TrajectoryError&) {
        return estimated_seconds(run);
      }
    case RunState::simulated:
      return estimated_seconds(run, run.steps, false);
    case RunState::complete:
      break;
  }
  return 0.0;
}

double estimated_wall(const std::vector<Run>& runs, int jobs, int threads) {
  // Largest first onto the slot that frees first (as the sweep does). Threads beyond one are
  // counted at the 2-thread efficiency measured for a step (1.75x for 2: docs/performance.md, the whole step).
  std::vector<double> costs;
  for (const Run& r : runs) costs.push_back(estimated_seconds(r));
  std::sort(costs.rbegin(), costs.rend());
  const double speedup = threads <= 1 ? 1.0 : 0.875 * threads;
  std::priority_queue<double, std::vector<double>, std::greater<>> slots;
  for (int s = 0; s < std::max(1, jobs); ++s) slots.push(0.0);
  double wall = 0;
  for (double c : costs) {
    const double t = slots.top() + c / speedup;
    slots.pop();
    slots.push(t);
    wall = std::max(wall, t);
  }
  return wall;
}

}  // namespace shoal::study::detail
