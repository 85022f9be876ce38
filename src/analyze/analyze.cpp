#include "shoal/analyze/analyze.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <vector>

#include <Kokkos_Core.hpp>
#include <nlohmann/json.hpp>

#include "analysis_file.hpp"
#include "kernels/flow.hpp"
#include "kernels/flow_switch.hpp"
#include "kernels/fmm.hpp"
#include "kernels/update.hpp"
#include "shoal/analysis/correlation.hpp"
#include "shoal/analysis/school_measures.hpp"
#include "shoal/analysis/time_series.hpp"
#include "shoal/analysis/turn.hpp"
#include "shoal/neighbours/delaunay.hpp"
#include "shoal/analyze/analyze_options.hpp"
#include "shoal/io/output_file.hpp"
#include "shoal/run/run.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/io/trajectory.hpp"
#include "shoal/core/version.hpp"

namespace shoal::analysis {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr const char* analysis_format = "shoal-analysis";
constexpr std::int64_t analysis_format_version = 1;

std::string without_h5(const std::string& path) {
  const std::string suffix = ".h5";
  if (path.size() > suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(),
                                                  suffix) == 0)
    return path.substr(0, path.size() - suffix.size());
  return path;
}

bool exists(const std::string& path) {
  struct stat info {};
  return ::lstat(path.c_str(), &info) == 0;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// ---- interrupts ---------------------------------------------------------------------------------

volatile std::sig_atomic_t interrupt_signal = 0;
extern "C" void note_interrupt(int signal) { interrupt_signal = signal; }

/// SIGINT and SIGTERM stop the analysis where it next looks (after each frame, each read of the
/// turn, each lag), so that its temporary file is removed and nothing is written; the previous
/// handlers come back afterwards.
class InterruptHandlers {
 public:
  InterruptHandlers() {
    interrupt_signal = 0;
    int_ = std::signal(SIGINT, note_interrupt);
    term_ = std::signal(SIGTERM, note_interrupt);
  }
  ~InterruptHandlers() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
  }
  InterruptHandlers(const InterruptHandlers&) = delete;
  InterruptHandlers& operator=(const InterruptHandlers&) = delete;

 private:
  void (*int_)(int) = SIG_DFL;
  void (*term_)(int) = SIG_DFL;
};

struct Interrupted {
  int signal;
};

void stop_if_interrupted() {
  if (interrupt_signal != 0) throw Interrupted{int(interrupt_signal)};
}

// ---- progress -----------------------------------------------------------------------------------

std::string clock_time(double seconds) {
  const long s = long(seconds + 0.5);
  char text[32];
  if (s >= 3600)
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

/// \brief Progress on stderr, phase by phase (the frames; the turn's frames and its lags): a bar,
/// done of total, the elapsed time and the ETA of the phase, on a line that rewrites itself on a
/// terminal, or a line every 5 s (and at the end of each phase) otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  ~Progress() { end_line(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void start(const char* phase, std::size_t total) {
    end_line();
    phase_ = phase;
    total_ = total;
    started_ = timer_.seconds();
    shown_ = -1e300;
  }
  /// done of the phase's total, with a detail (the frame's time, say).
  void update(std::size_t done, const std::string& detail = "") {
    if (quiet_) return;
    const double now = timer_.seconds();
    if (done < total_ && now - shown_ < (tty_ ? 0.25 : 5.0)) return;
    shown_ = now;
    const double elapsed = now - started_;
    const double eta = done > 0 ? elapsed * double(total_ - done) / double(done) : 0.0;
    constexpr int width = 24;
    const int filled = total_ > 0 ? int(double(width) * double(done) / double(total_)) : width;
    const std::string bar = std::string(std::size_t(filled), '#') +
                            std::string(std::size_t(width - filled), '.');
    std::fprintf(stderr, "%sanalyze: %-11s [%s] %zu/%zu%s%s  %s elapsed, ETA %s%s",
                 tty_ ? "\r\033[K" : "", phase_, bar.c_str(), done, total_,
                 detail.empty() ? "" : "  ", detail.c_str(), clock_time(elapsed).c_str(),
                 clock_time(eta).c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
    open_line_ = tty_;
  }
  /// Ends a line left open on a terminal, before other output.
  void end_line() {
    if (open_line_) std::fputc('\n', stderr);
    open_line_ = false;
  }

 private:
  bool quiet_, tty_, open_line_ = false;
  const char* phase_ = "";
  std::size_t total_ = 0;
  double started_ = 0.0, shown_ = -1e300;
  Kokkos::Timer timer_;
};

void validate(const AnalyzeOptions& o) {
  if (o.input.empty()) throw UsageError("no trajectory given (shoal analyze RUN.h5)");
  validate_analyze_options(o);  // the options' ranges and their combinations
}

/// Fish turning together: more than this and the n x n delay matrices no longer fit in memory.
constexpr std::size_t max_turn_fish = 20000;

/// The turn: the frames of its window, the fish it is about, and what analyse_turn makes of them.
struct TurnAnalysis {
  std::vector<std::int64_t> frames;
  std::vector<int> fish;
  std::vector<double> time;
  double density = nan;
  Turn turn;
};

/// The turn window's frames, checked before any output is made.
std::vector<std::int64_t> turn_frames(const AnalyzeOptions& o, const std::vector<double>& times,
                                      double slack) {
  std::vector<std::int64_t> frames;
  for (std::size_t k = 0; k < times.size(); ++k)
    if (times[k] >= o.turn_from - slack && times[k] <= o.turn_to + slack)
      frames.push_back(std::int64_t(k));
  if (frames.size() < 3)
    throw UsageError("--turn " + number(o.turn_from) + ":" + number(o.turn_to) + " holds " +
                     std::to_string(frames.size()) +
                     " complete frames; a turn needs at least three");
  const double spacing = (times[std::size_t(frames.back())] - times[std::size_t(frames.front())]) /
                         double(frames.size() - 1);
  if (o.turn_max_lag > 0 && std::lround(o.turn_max_lag / spacing) < 1)
    throw UsageError("--turn-max-lag " + number(o.turn_max_lag) +
                     " is shorter than half the turn's frame spacing " + number(spacing) +
                     ": no lag to try");
  return frames;
}

TurnAnalysis analyse_turn_window(const AnalyzeOptions& o, const TrajectoryReader& reader,
                                 std::vector<std::int64_t> frames, Progress& progress) {
  TurnAnalysis a;
  a.frames = std::move(frames);
  const HostState start = reader.frame(a.frames.front());
  const std::size_t n_all = start.size();
  if (o.turn_cluster >= 0) {
    const Clustering c = hdbscan(start.x, start.y, o.hdbscan);
    if (o.turn_cluster >= c.count)
      throw UsageError("--turn-cluster " + std::to_string(o.turn_cluster) + ": the turn's first frame has " +
                       std::to_string(c.count) + " clusters");
    for (std::size_t i = 0; i < n_all; ++i)
      if (c.labels[i] == o.turn_cluster) a.fish.push_back(int(i));
  } else if (!o.turn_fish.empty()) {
    a.fish = o.turn_fish;
    std::sort(a.fish.begin(), a.fish.end());
    a.fish.erase(std::unique(a.fish.begin(), a.fish.end()), a.fish.end());
    if (std::size_t(a.fish.back()) >= n_all)
      throw UsageError("--turn-fish: fish " + std::to_string(a.fish.back()) + " does not exist (N = " +
                       std::to_string(n_all) + ")");
  } else {
    a.fish.resize(n_all);
    for (std::size_t i = 0; i < n_all; ++i) a.fish[i] = int(i);
  }
  if (a.fish.size() < 2) throw UsageError("--turn: fewer than two fish to compare");
  if (a.fish.size() > max_turn_fish)
    throw UsageError("--turn over " + std::to_string(a.fish.size()) + " fish: at most " +
                     std::to_string(max_turn_fish) + " (name a set with --turn-fish or --turn-cluster)");
  const std::size_t n = a.fish.size(), m = a.frames.size();
  std::vector<double> x(n * m), y(n * m);
  progress.start("turn frames", m);
  for (std::size_t k = 0; k < m; ++k) {
    stop_if_interrupted();
    const HostState s = k == 0 ? start : reader.frame(a.frames[k]);
    progress.update(k + 1);
    a.time.push_back(s.time);
    for (std::size_t q = 0; q < n; ++q) {
      x[q * m + k] = s.x[std::size_t(a.fish[q])];
      y[q * m + k] = s.y[std::size_t(a.fish[q])];
    }
  }
  const double area = convex_hull(start.x, start.y, a.fish).area;
  a.density = area > 0 ? double(n) / area : nan;
  TurnOptions options;
  const double spacing = (a.time.back() - a.time.front()) / double(m - 1);
  options.max_lag = o.turn_max_lag < 0 ? -1 : int(std::lround(o.turn_max_lag / spacing));
  options.fit_fraction = o.turn_fit;
  const int lags = options.max_lag < 0 ? int(m) - 1 : std::min(options.max_lag, int(m) - 1);
  progress.start("turn delays", std::size_t(lags) + 1);
  options.after_lag = [&](int done, int) {
    progress.update(std::size_t(done));
    stop_if_interrupted();
  };
  a.turn = analyse_turn(x, y, a.time, a.density, options);
  return a;
}

/// v_i = p_i + U_i, the actual velocity, per frame.
struct Velocities {
  std::vector<double> x, y;
};

/// \brief The frames' actual velocities, with U summed on the default execution space as the run
/// summed it: by its recorded flow method (`--flow auto` for a file that predates the record), so
/// that a large school costs an FMM per frame, not a direct sum.
class ActualVelocities {
 public:
  using Space = Kokkos::DefaultExecutionSpace;
  using Memory = Space::memory_space;

  /// A file without I_f (imported tracks): v = p, U is not summed.
  explicit ActualVelocities(const RunInfo& info)
      : I_f_(std::isnan(info.params.I_f) ? 0.0 : info.params.I_f),
        switch_distance_(info.params.flow_switch_distance) {
    const FlowMethod method =
        FlowMethod::named(info.flow, info.flow_tol > 0 ? info.flow_tol : FlowMethod{}.tolerance);
    if (method.uses_fmm(info.N))
      fmm_ = std::make_unique<FmmFlow<Space>>(FmmParameters{method.tolerance});
  }

  /// `graph`: the frame's neighbours, from which the run's short-distance switch (if it had one)
  /// takes each fish's nearest neighbour, as the run's step did.
  Velocities operator()(const HostState& s, const NeighbourGraph<Kokkos::HostSpace>& graph) {
    using View = Kokkos::View<double*, Memory>;
    const std::size_t n = s.size();
    auto to_device = [](const char* label, const std::vector<double>& values) {
      View v(Kokkos::view_alloc(Kokkos::WithoutInitializing, std::string(label)), values.size());
      Kokkos::deep_copy(v, Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged>(
                               values.data(), values.size()));
      return v;
    };
    const Space space;
    const View x = to_device("shoal::analyze::x", s.x), y = to_device("shoal::analyze::y", s.y),
               theta = to_device("shoal::analyze::theta", s.theta);
    const View c("shoal::analyze::cos", n), sn("shoal::analyze::sin", n),
        c_re("shoal::analyze::c_re", n), c_im("shoal::analyze::c_im", n);
    Velocities out{std::vector<double>(n), std::vector<double>(n)};
    if (I_f_ == 0.0) {
      for (std::size_t i = 0; i < n; ++i) {
        out.x[i] = std::cos(s.theta[i]);
        out.y[i] = std::sin(s.theta[i]);
      }
      return out;
    }
    FlowField<Memory> flow(n);
    headings<Space, Memory>(space, theta, c, sn);
    dipole_strengths<Space, Memory>(space, I_f_, c, sn, c_re, c_im);
    if (fmm_) {
      fmm_->compute(space, x, y, c_re, c_im, flow);
    } else {
      direct_flow<Space, Memory>(space, x, y, c_re, c_im, flow);
    }
    if (switch_distance_ > 0) {
      // Copied as the simulation copies its graph (a GPU's Views are not the host's).
      const NeighbourGraph<Memory> on_device{
          Kokkos::View<int*, Memory>("shoal::analyze::offsets", graph.offsets.extent(0)),
          Kokkos::View<int*, Memory>("shoal::analyze::indices", graph.indices.extent(0))};
      Kokkos::deep_copy(space, on_device.offsets, graph.offsets);
      Kokkos::deep_copy(space, on_device.indices, graph.indices);
      apply_flow_switch<Space, Memory>(space, switch_distance_, x, y, on_device, flow);
    }
    const auto u = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flow.u);
    const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), flow.v);
    for (std::size_t i = 0; i < n; ++i) {
      out.x[i] = std::cos(s.theta[i]) + u(i);
      out.y[i] = std::sin(s.theta[i]) + v(i);
    }
    return out;
  }

 private:
  double I_f_;
  double switch_distance_;  // H of the run's short-distance switch; 0: none
  std::unique_ptr<FmmFlow<Space>> fmm_;  // null: the direct sum
};

/// P = |sum p| / n and <v> over a group (all fish when members is empty).
struct Motion {
  double polarization = nan, vx = nan, vy = nan;
  double speed() const { return std::hypot(vx, vy); }
};

Motion group_motion(const HostState& s, const Velocities& v, const std::vector<int>& members) {
  const std::size_t n = members.empty() ? s.size() : members.size();
  double px = 0, py = 0, vx = 0, vy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = members.empty() ? k : std::size_t(members[k]);
    px += std::cos(s.theta[i]);
    py += std::sin(s.theta[i]);
    vx += v.x[i];
    vy += v.y[i];
  }
  if (n == 0) return {};
  return {std::hypot(px, py) / double(n), vx / double(n), vy / double(n)};
}

/// How far C(r) of a group is binned: its group length, or less where a few fish were flung far
/// out (strays; shoal.plot.strays_of, the same rule): a fish farther from the group's median
/// position than stray_factor times the reach of all but max(2, N/100) of them. Past twice that
/// distance lie only pairs with a stray, and bins out to a stray 57,800 away gave a 100-fish
/// run 115,600 bins a frame (1.9 GB of C(r) over 1001 frames); no bin nearer changes.
double correlation_reach(const std::vector<double>& x, const std::vector<double>& y,
                         double group_length) {
  constexpr double stray_factor = 3.0;
  const std::size_t n = x.size();
  const std::size_t kept = n - std::min(n, std::max<std::size_t>(2, n / 100));
  if (kept == 0) return group_length;
  auto median = [](std::vector<double> v) {
    const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    if (v.size() % 2 == 1) return *mid;
    return 0.5 * (*mid + *std::max_element(v.begin(), mid));
  };
  const double mx = median(x), my = median(y);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = std::hypot(x[i] - mx, y[i] - my);
  std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(kept - 1), r.end());
  const double reach = std::max(r[kept - 1], 1.0);
  return std::min(group_length, 2.0 * stray_factor * reach);
}

/// The speed fluctuates only if its standard deviation over the group exceeds this many ulps of
/// the mean speed. Without flow every |v| = |p| = 1 up to the rounding of cos, sin and hypot (a
/// few ulps; the deviation is about 1e-17 to 1e-16), and C(r) of that rounding drew values up to
/// 0.14 as if they were data; 256 ulps (5.7e-14 of the mean) is hundreds of times the rounding
/// and 10^11 times below the fluctuations that flow gives (0.05 to 0.17 of the mean at
/// I_f = 0.01, N = 60 and 1000).
constexpr double speed_rounding_ulps = 256;

/// C(r) of the velocity and of the speed fluctuations of a group about its own means, out to its
/// correlation_reach; xi is C's zero crossing where it means something (correlation_length),
/// xi_speed the exponential fit's length. Where the speed does not fluctuate (speed_spread, the
/// standard deviation over the mean speed, at rounding level) C_v is NaN in every bin.
struct Fluctuations {
  Correlation velocity, speed;
  double xi = nan, xi_speed = nan;
  const char* xi_reason = "";
  bool speed_fluctuates = true;
  double speed_spread = nan;
};

Fluctuations fluctuation_correlations(const HostState& s, const Velocities& v,
                                      const std::vector<int>& members, const Motion& motion,
                                      double group_length, double bin_width) {
  const std::size_t n = members.empty() ? s.size() : members.size();
  std::vector<double> x(n), y(n), dvx(n), dvy(n), ds(n);
  double mean_speed = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = members.empty() ? k : std::size_t(members[k]);
    x[k] = s.x[i];
    y[k] = s.y[i];
    dvx[k] = v.x[i] - motion.vx;
    dvy[k] = v.y[i] - motion.vy;
    ds[k] = std::hypot(v.x[i], v.y[i]);
    mean_speed += ds[k];
  }
  mean_speed /= double(n);
  double variance = 0;
  for (double& d : ds) {
    d -= mean_speed;
    variance += d * d;
  }
  Fluctuations f;
  f.speed_spread = std::sqrt(variance / double(n)) / mean_speed;
  f.speed_fluctuates =
      f.speed_spread > speed_rounding_ulps * std::numeric_limits<double>::epsilon();
  // A group length past 10^6 bins is a damaged frame, whatever its strays.
  if ((group_length + bin_width) / bin_width > max_correlation_bins)
    throw UsageError("a group of " + std::to_string(n) + " fish spans " + number(group_length) +
                     ", more than 10^6 bins of --corr-bin-width " + number(bin_width) +
                     " for C(r): a damaged frame, or coordinates in other units (give a wider "
                     "--corr-bin-width, or --no-correlation)");
  // The farthest pair binned falls in the last bin.
  const double range = correlation_reach(x, y, group_length) + bin_width;
  f.velocity = correlation_function(x, y, dvx, dvy, bin_width, range);
  f.speed = correlation_function(x, y, ds, {}, bin_width, range);
  const CorrelationLength length = correlation_length(f.velocity);
  f.xi = length.xi;
  f.xi_reason = length.reason;
  if (f.speed_fluctuates) {
    f.xi_speed = exponential_fit(f.speed).length;
  } else {
    std::fill(f.speed.c.begin(), f.speed.c.end(), nan);
  }
  return f;
}

/// What /correlation/speed's undefined_reason says.
std::string speed_still_reason(std::size_t still, std::size_t frames, double spread) {
  char text[320];
  std::snprintf(text, sizeof text,
                "the speed does not fluctuate in %zu of %zu frames: its standard deviation, at "
                "most %.2g of the mean speed, is at rounding level (below %g ulps, %.2g of the "
                "mean); C_v(r) and xi_v are NaN there",
                still, frames, spread, speed_rounding_ulps,
                speed_rounding_ulps * std::numeric_limits<double>::epsilon());
  return text;
}

/// One row per cluster per frame.
struct ClusterTable {
  std::vector<std::int64_t> frame, label, size;
  std::vector<double> polarization, speed, heading, group_length, xi, xi_speed;
};

/// The per-frame series, in the order of the analysed frames.
struct Series {
  std::vector<std::int64_t> index, step, cluster_count;
  std::vector<double> time, polarization, vx, vy, speed, cos_orientation, group_length, hull_area,
      density, nnd, vnd, second_shell, xi, xi_speed;
};

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  std::size_t count = 0;
  for (const double x : v)
    if (std::isfinite(x)) {
      sum += x;
      ++count;
    }
  return count ? sum / double(count) : nan;
}

template <class T>
std::vector<double> as_double(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}

/// Rows of unequal length as one matrix, padded with NaN.
std::vector<double> padded(const std::vector<std::vector<double>>& rows, std::size_t cols) {
  std::vector<double> m(rows.size() * cols, nan);
  for (std::size_t r = 0; r < rows.size(); ++r)
    std::copy(rows[r].begin(), rows[r].end(), m.begin() + std::ptrdiff_t(r * cols));
  return m;
}

}  // namespace

std::string default_analysis_path(const std::string& input) {
  return without_h5(input) + ".analysis.h5";
}
std::string default_summary_path(const std::string& input) {
  return without_h5(input) + ".summary.json";
}

namespace {

/// What the summary and the message say of a run whose last frame is short of its T: a run still
/// being written looks the same as one that was killed.
constexpr const char* run_incomplete = "incomplete (still running, or killed)";

constexpr const char* spectrum_method =
    "periodogram of dP/dt (FFTW) after a least-squares line is subtracted and a periodic Hann "
    "window applied; peak: the largest bin up to max_frequency, called only above the lowest "
    "resolved bin and when Fisher's g test rejects white noise at spectrum_alpha";

/// Summary keys whose values are text: null ones become empty strings as root attributes.
bool is_text_key(const std::string& key) {
  const std::string suffix = "_reason";
  return key.size() > suffix.size() &&
         key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// The analysed frames (by their steps) on one uniform grid: the first frame, then every frame
/// on the grid of the first two's spacing, up to the first one missing. A frame off the grid
/// (a restart keeps a finished run's off-grid last frame) is skipped.
std::vector<std::size_t> uniform_frames(const std::vector<std::int64_t>& steps) {
  std::vector<std::size_t> grid;
  if (steps.empty()) return grid;
  grid.push_back(0);
  if (steps.size() < 2 || steps[1] <= steps[0]) return grid;
  const std::int64_t spacing = steps[1] - steps[0];
  for (std::size_t f = 1; f < steps.size(); ++f) {
    const std::int64_t next = steps[grid.back()] + spacing;
    if (steps[f] == next) grid.push_back(f);
    else if (steps[f] > next) break;  // a frame of the grid is missing
  }
  return grid;
}

}  // namespace

int analyze(const AnalyzeOptions& o) {
  validate(o);
  const std::string out = o.out.empty() ? default_analysis_path(o.input) : o.out;
  const std::string json_path = o.json.empty() ? default_summary_path(o.input) : o.json;
  if (out == o.input || json_path == o.input)
    throw UsageError("the output would replace the trajectory '" + o.input + "'");
  if (out == json_path) throw UsageError("--out and --json name the same file '" + out + "'");
  check_output_path(out, o.out.empty() ? "the analysis" : "--out");
  check_output_path(json_path, o.json.empty() ? "the summary" : "--json");
  for (const std::string& path : {out, json_path})
    if (!o.overwrite && exists(path))
      throw UsageError("'" + path + "' exists; pass --overwrite to replace it");

  std::unique_ptr<TrajectoryReader> reader;
  try {
    reader = std::make_unique<TrajectoryReader>(o.input);
  } catch (const TrajectoryError& e) {
    throw UsageError(e.what());
  }
  const RunInfo& info = reader->info();
  const std::vector<double> times = reader->times();
  if (times.empty()) throw UsageError("'" + o.input + "' has no complete frame");
  if (o.from > info.T)
    throw UsageError("--from " + number(o.from) + " is past the run's end T = " + number(info.T));
  // A frame belongs to the window within a tenth of a step: times are sums of dt (a file without
  // dt: a tenth of its smallest frame spacing).
  double step_time = info.params.dt;
  if (!(step_time > 0)) {
    step_time = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < times.size(); ++k)
      if (times[k] > times[k - 1]) step_time = std::min(step_time, times[k] - times[k - 1]);
    if (!std::isfinite(step_time)) step_time = 0.0;
  }
  const double slack = 0.1 * step_time;
  std::vector<std::int64_t> window, selected;
  for (std::size_t k = 0; k < times.size(); ++k)
    if (times[k] >= o.from - slack && times[k] <= o.to + slack) window.push_back(std::int64_t(k));
  for (std::size_t k = 0; k < window.size(); k += std::size_t(o.every)) selected.push_back(window[k]);
  if (selected.empty())
    throw UsageError("no complete frame of '" + o.input + "' lies in [" + number(o.from) + ", " +
                     number(o.to) + "] (its frames span t = " + number(times.front()) + " to " +
                     number(times.back()) + ")");
  // A killed run: its last complete frame is short of T (or a torn frame follows it). A file
  // without T (imported tracks) ends where it ends.
  const bool run_complete = (std::isnan(info.T) || times.back() >= info.T - slack) &&
                            reader->stored_frames() == reader->frame_count();

  const std::vector<std::int64_t> turn_window =
      o.turn ? turn_frames(o, times, slack) : std::vector<std::int64_t>{};

  const std::size_t frames = selected.size();
  const std::size_t n = std::size_t(info.N);
  Progress progress(o.quiet);
  const InterruptHandlers handlers;
  // Both names are claimed before any work (detail::Claim): an analysis started while another
  // writes the same files is refused at once, as it is once that one has finished; --overwrite
  // replaces a finished file, not one being written.
  const auto refused = [](const std::string& path, const detail::Problem& e) {
    const bool busy = dynamic_cast<const detail::BeingWritten*>(&e) != nullptr;
    return UsageError("cannot write '" + path + "': " + e.what() +
                      (busy ? "; wait for that analysis to end, or write elsewhere with --out and "
                              "--json"
                            : ""));
  };
  const auto claimed = [&](const std::string& path, auto&& make) {
    try {
      return make();
    } catch (const detail::BeingWritten& e) {
      throw refused(path, e);
    } catch (const detail::AlreadyExists& e) {
      throw refused(path, e);
    }
  };
  const detail::Existing existing = o.overwrite ? detail::Existing::replace
                                                : detail::Existing::refuse;
  try {
  const auto summary_claim =
      claimed(json_path, [&] { return std::make_unique<detail::Claim>(json_path, existing); });
  const auto file_owner =
      claimed(out, [&] { return std::make_unique<AnalysisFile>(out, o.overwrite); });
  AnalysisFile& file = *file_owner;
  if (o.clusters)
    file.create_int_matrix("/clusters/labels", frames, n,
                           {"1", "HDBSCAN cluster of each fish, analysed frame x fish (-1: noise); "
                                 "clusters numbered by their smallest fish index"});

  Series series;
  ClusterTable table;
  std::vector<std::int64_t> cluster_offsets{0};
  std::vector<std::vector<double>> corr_velocity, corr_speed;
  std::map<std::string, std::size_t> xi_undefined;  // frames of each reason for a NaN xi
  std::size_t speed_still = 0;                      // frames whose speed does not fluctuate
  double speed_spread_max = 0;
  std::vector<double> fit_length, fit_xi;  // the (L, xi) of every polarized group
  DelaunayNeighbours delaunay;
  NeighbourGraph<Kokkos::HostSpace> graph;
  ActualVelocities actual_velocities(info);

  progress.start("frames", frames);
  for (std::size_t f = 0; f < frames; ++f) {
    stop_if_interrupted();
    const HostState s = reader->frame(selected[f]);
    Kokkos::View<const double*, Kokkos::HostSpace, Kokkos::MemoryUnmanaged> hx(s.x.data(), n),
        hy(s.y.data(), n);
    try {
      delaunay.build(hx, hy, graph, NeighbourEdges::voronoi);
    } catch (const std::exception& e) {
      throw UsageError("frame " + std::to_string(selected[f]) + " of '" + o.input +
                       "' cannot be triangulated: " + e.what());
    }
    const Velocities v = actual_velocities(s, graph);
    const Motion school = group_motion(s, v, {});
    const Hull hull = convex_hull(s.x, s.y);
    const NeighbourDistances spacing = neighbour_distances(s.x, s.y, graph);
    auto correlations = [&](const std::vector<int>& members, const Motion& motion, double length) {
      try {
        return fluctuation_correlations(s, v, members, motion, length, o.corr_bin_width);
      } catch (const UsageError& e) {
        throw UsageError("frame " + std::to_string(selected[f]) + " of '" + o.input + "': " +
                         e.what());
      }
    };

    series.index.push_back(selected[f]);
    series.step.push_back(s.step);
    series.time.push_back(s.time);
    series.polarization.push_back(school.polarization);
    series.vx.push_back(school.vx);
    series.vy.push_back(school.vy);
    series.speed.push_back(school.speed());
    series.cos_orientation.push_back(school.vx / school.speed());
    series.group_length.push_back(hull.diameter);
    series.hull_area.push_back(hull.area);
    series.density.push_back(hull.area > 0 ? double(n) / hull.area : nan);
    series.nnd.push_back(spacing.nnd);
    series.vnd.push_back(spacing.vnd);
    series.second_shell.push_back(spacing.second_shell);

    if (o.correlation && n >= 2) {
      const Fluctuations c = correlations({}, school, hull.diameter);
      corr_velocity.push_back(c.velocity.c);
      corr_speed.push_back(c.speed.c);
      series.xi.push_back(c.xi);
      series.xi_speed.push_back(c.xi_speed);
      if (*c.xi_reason != '\0') ++xi_undefined[c.xi_reason];
      if (!c.speed_fluctuates) {
        ++speed_still;
        speed_spread_max = std::max(speed_spread_max, c.speed_spread);
      }
      if (!o.clusters && school.polarization > o.corr_min_polarization && std::isfinite(c.xi)) {
        fit_length.push_back(hull.diameter);
        fit_xi.push_back(c.xi);
      }
    } else {
      if (o.correlation) {  // one fish: no pair, no bin, but still a row (F x 0)
        corr_velocity.emplace_back();
        corr_speed.emplace_back();
        ++xi_undefined[correlation_length(Correlation{}).reason];
      }
      series.xi.push_back(nan);
      series.xi_speed.push_back(nan);
    }

    if (o.clusters) {
      const Clustering clustering = hdbscan(s.x, s.y, o.hdbscan);
      file.write_row("/clusters/labels", f, clustering.labels);
      series.cluster_count.push_back(clustering.count);
      std::vector<std::vector<int>> members(std::size_t(clustering.count));
      for (std::size_t i = 0; i < n; ++i)
        if (clustering.labels[i] >= 0) members[std::size_t(clustering.labels[i])].push_back(int(i));
      for (int c = 0; c < clustering.count; ++c) {
        const std::vector<int>& m = members[std::size_t(c)];
        const Motion motion = group_motion(s, v, m);
        const double length = convex_hull(s.x, s.y, m).diameter;
        double xi = nan, xi_speed = nan;
        if (o.correlation && motion.polarization > o.corr_min_polarization &&
            int(m.size()) >= o.corr_min_size) {
          const Fluctuations fc = correlations(m, motion, length);
          xi = fc.xi;
          xi_speed = fc.xi_speed;
          if (std::isfinite(xi)) {
            fit_length.push_back(length);
            fit_xi.push_back(xi);
          }
        }
        table.frame.push_back(std::int64_t(f));
        table.label.push_back(c);
        table.size.push_back(std::int64_t(m.size()));
        table.polarization.push_back(motion.polarization);
        table.speed.push_back(motion.speed());
        table.heading.push_back(std::atan2(motion.vy, motion.vx));
        table.group_length.push_back(length);
        table.xi.push_back(xi);
        table.xi_speed.push_back(xi_speed);
      }
      cluster_offsets.push_back(std::int64_t(table.frame.size()));
    }
    progress.update(f + 1, "t " + number(s.time));
  }
  stop_if_interrupted();

  // Over the run. The spectra need a uniform grid: the frames on the grid of the first spacing,
  // up to its first gap (an off-grid frame that a restart kept is left out).
  const WindowStatistics p_stats = last_fraction_statistics(series.polarization, o.last_fraction);
  const std::vector<std::size_t> grid = uniform_frames(series.step);
  const double spacing =
      grid.size() >= 2 ? series.time[grid[1]] - series.time[grid[0]] : nan;
  std::vector<double> p_uniform, cos_uniform;
  for (const std::size_t f : grid) {
    p_uniform.push_back(series.polarization[f]);
    cos_uniform.push_back(series.cos_orientation[f]);
  }
  const std::vector<double> dpdt = derivative(p_uniform, spacing);
  const Spectrum spectrum_dpdt = dominant_frequency_of(dpdt, spacing, o.max_frequency);
  const Spectrum spectrum_cos =
      dominant_frequency_of(derivative(cos_uniform, spacing), spacing, o.max_frequency);
  const LinearFit xi_fit = linear_fit(fit_length, fit_xi);

  TurnAnalysis turn;
  if (o.turn) turn = analyse_turn_window(o, *reader, turn_window, progress);
  stop_if_interrupted();
  progress.end_line();

  // The summary: every key always present (docs/reference/formats.md), null where an analysis was not asked for or
  // found nothing, with a reason where it says why.
  const auto or_null = [](bool present, const auto& value) {
    return present ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
  };
  const auto finite_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  const auto reason = [](const Spectrum& s) {
    return s.reason.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s.reason);
  };
  nlohmann::ordered_json summary;
  summary["format"] = "shoal-analysis-summary";
  summary["format_version"] = analysis_format_version;
  summary["source"] = o.input;
  summary["analysis_file"] = out;
  summary["shoal_version"] = version();
  summary["N"] = info.N;
  summary["frames_analysed"] = frames;
  summary["first_time"] = series.time.front();
  summary["last_time"] = series.time.back();
  summary["run_complete"] = run_complete;
  summary["run_status"] = run_complete ? "complete" : run_incomplete;
  summary["run_T"] = finite_or_null(info.T);  // null for a file without T
  // v = p + U, or v = p where the file has no I_f (imported tracks: U is unknown).
  summary["velocity"] = std::isnan(info.params.I_f) ? "heading only (no I_f in the file)" : "p + U";
  summary["last_complete_frame_time"] = times.back();
  summary["polarization_mean_last80"] = finite_or_null(p_stats.mean);
  summary["polarization_std_last80"] = finite_or_null(p_stats.std);
  summary["frame_spacing"] = finite_or_null(spacing);
  summary["frames_in_spectrum"] = grid.size();
  summary["dominant_frequency_dPdt"] = finite_or_null(spectrum_dpdt.frequency);
  summary["dominant_frequency_dPdt_p_value"] = finite_or_null(spectrum_dpdt.p_value);
  summary["splitting_merging_time"] = finite_or_null(1.0 / spectrum_dpdt.frequency);
  summary["splitting_merging_time_reason"] = reason(spectrum_dpdt);
  summary["dominant_frequency_dcos_orientation_dt"] = finite_or_null(spectrum_cos.frequency);
  summary["dominant_frequency_dcos_orientation_dt_p_value"] = finite_or_null(spectrum_cos.p_value);
  summary["dominant_frequency_dcos_orientation_dt_reason"] = reason(spectrum_cos);
  summary["clusters_mean"] =
      o.clusters ? finite_or_null(mean_of(as_double(series.cluster_count))) : nullptr;
  summary["nnd_mean"] = finite_or_null(mean_of(series.nnd));
  summary["vnd_mean"] = finite_or_null(mean_of(series.vnd));
  summary["vnd_second_shell_mean"] = finite_or_null(mean_of(series.second_shell));
  summary["density_mean"] = finite_or_null(mean_of(series.density));
  summary["group_length_mean"] = finite_or_null(mean_of(series.group_length));
  summary["speed_mean"] = finite_or_null(mean_of(series.speed));
  const bool corr = o.correlation;
  summary["xi_mean"] = corr ? finite_or_null(mean_of(series.xi)) : nullptr;
  summary["xi_speed_mean"] = corr ? finite_or_null(mean_of(series.xi_speed)) : nullptr;
  // Why the speed's C(r) is missing in some frames (null where it is in none).
  summary["xi_speed_reason"] = or_null(corr && speed_still > 0,
                                       speed_still_reason(speed_still, frames, speed_spread_max));
  summary["xi_vs_L_points"] = or_null(corr, xi_fit.points);
  summary["xi_vs_L_slope"] = corr ? finite_or_null(xi_fit.slope) : nullptr;
  summary["xi_vs_L_intercept"] = corr ? finite_or_null(xi_fit.intercept) : nullptr;
  summary["xi_vs_L_r2"] = corr ? finite_or_null(xi_fit.r2) : nullptr;
  summary["information_speed"] = o.turn ? finite_or_null(turn.turn.speed.slope) : nullptr;
  summary["information_speed_r2"] = o.turn ? finite_or_null(turn.turn.speed.r2) : nullptr;
  summary["information_speed_intercept"] =
      o.turn ? finite_or_null(turn.turn.speed.intercept) : nullptr;
  summary["turn_fish"] = or_null(o.turn, turn.fish.size());
  summary["turn_frames"] = or_null(o.turn, turn.frames.size());
  summary["turn_density"] = o.turn ? finite_or_null(turn.density) : nullptr;
  nlohmann::ordered_json& options = summary["options"];
  options["from"] = finite_or_null(o.from);  // null: from the first frame
  options["to"] = finite_or_null(o.to);      // null: to the last
  options["every"] = o.every;
  options["clusters"] = o.clusters;
  options["min_cluster_size"] = o.hdbscan.min_cluster_size;
  options["min_samples"] = o.hdbscan.min_samples == 0 ? o.hdbscan.min_cluster_size
                                                       : o.hdbscan.min_samples;
  options["allow_single_cluster"] = o.hdbscan.allow_single_cluster;
  options["single_cluster_margin"] = o.hdbscan.single_cluster_margin;
  options["correlation"] = o.correlation;
  options["corr_bin_width"] = o.corr_bin_width;
  options["corr_min_polarization"] = o.corr_min_polarization;
  options["corr_min_size"] = o.corr_min_size;
  options["turn"] = o.turn;
  options["turn_from"] = or_null(o.turn, o.turn_from);
  options["turn_to"] = or_null(o.turn, o.turn_to);
  options["turn_cluster"] = or_null(o.turn_cluster >= 0, o.turn_cluster);
  options["turn_fish_given"] = !o.turn_fish.empty();
  options["turn_max_lag"] = or_null(o.turn_max_lag > 0, o.turn_max_lag);  // null: every lag
  options["turn_fit"] = o.turn_fit;
  options["last_fraction"] = o.last_fraction;
  options["max_frequency"] = o.max_frequency;
  options["spectrum_alpha"] = spectrum_alpha;
  options["spectrum_method"] = spectrum_method;
  options["density_area"] = "convex hull";

  // Units: "model length" = U / attraction rate, "model time" = 1 / attraction rate (MODEL.md).
  const char* length = "model length";
  const char* velocity = "model length / model time";
  file.write("/frames/index", series.index,
             {"1", "index of each analysed frame in the trajectory's /frames (0-based)"});
  file.write("/frames/step", series.step, {"1", "step number of each analysed frame"});
  file.write("/frames/time", series.time, {"model time", "time of each analysed frame"});
  file.write("/series/polarization", series.polarization,
             {"1", "polarization P = |sum of headings| / N"});
  file.write("/series/mean_velocity_x", series.vx,
             {velocity, "x component of the mean velocity <v>, v = heading + flow U"});
  file.write("/series/mean_velocity_y", series.vy,
             {velocity, "y component of the mean velocity <v>, v = heading + flow U"});
  file.write("/series/speed", series.speed,
             {velocity, "|<v>|, the magnitude of the mean velocity (not the mean of the speeds)"});
  file.write("/series/cos_orientation", series.cos_orientation,
             {"1", "cosine of the angle of <v> to the x axis"});
  file.write("/series/group_length", series.group_length,
             {length, "group length L, the diameter of the convex hull"});
  file.write("/series/hull_area", series.hull_area,
             {"model length^2", "area of the convex hull (NaN for fewer than three hull vertices)"});
  file.write("/series/density", series.density,
             {"1 / model length^2", "N / hull area (NaN where the hull has no area)"});
  file.write("/series/nnd", series.nnd,
             {length, "mean nearest-neighbour distance (strict Voronoi neighbours)"});
  file.write("/series/vnd", series.vnd,
             {length, "mean distance to the strict Voronoi neighbours"});
  file.write("/series/vnd_second_shell", series.second_shell,
             {length, "mean distance to the second shell of Voronoi neighbours"});
  file.write("/series/dPdt", dpdt,
             {"1 / model time", "dP/dt by central differences over the frames_in_spectrum frames "
                                "on the first spacing's grid (the spectrum's input)"});
  if (o.correlation) {
    file.write("/series/xi", series.xi,
               {length, "xi, the first zero crossing of the school's velocity-fluctuation C(r)"});
    file.write("/series/xi_speed", series.xi_speed,
               {length, "xi_v, the length of the exponential fit to the speed-fluctuation C(r)"});
    std::size_t bins = 0;
    for (const auto& row : corr_velocity) bins = std::max(bins, row.size());
    std::vector<double> r(bins);
    for (std::size_t b = 0; b < bins; ++b) r[b] = (double(b) + 0.5) * o.corr_bin_width;
    file.write("/correlation/r", r, {length, "centre of each distance bin of C(r)"});
    file.write("/correlation/velocity", padded(corr_velocity, bins), corr_velocity.size(), bins,
               {"1", "C(r) of the velocity fluctuations, analysed frame x bin (NaN past L)"});
    file.write("/correlation/speed", padded(corr_speed, bins), corr_speed.size(), bins,
               {"1", "C(r) of the speed fluctuations, analysed frame x bin (NaN past L, and "
                     "where the speed does not fluctuate)"});
    const std::string of_frames = " of " + std::to_string(frames) + " frames";
    if (speed_still > 0) {
      const std::string reason = speed_still_reason(speed_still, frames, speed_spread_max);
      file.attribute("/correlation/speed", "undefined_reason", reason);
      file.attribute("/series/xi_speed", "undefined_reason", reason);
    }
    if (!xi_undefined.empty()) {
      std::string reason;
      for (const auto& [why, count] : xi_undefined)
        reason += (reason.empty() ? "" : "; ") + std::to_string(count) + of_frames + ": " + why;
      file.attribute("/series/xi", "undefined_reason", "xi is NaN in " + reason);
    }
  }
  if (o.clusters) {
    const std::string uncomputed = " (NaN where P <= " + number(o.corr_min_polarization) +
                                   ", fewer than " + std::to_string(o.corr_min_size) +
                                   " fish, or --no-correlation)";
    file.write("/series/cluster_count", series.cluster_count,
               {"1", "number of HDBSCAN clusters"});
    file.write("/clusters/offsets", cluster_offsets,
               {"1", "analysed frame f's clusters are rows offsets[f] to offsets[f+1] - 1 of "
                     "/clusters/table"});
    file.write("/clusters/table/frame", table.frame,
               {"1", "analysed-frame number of the row: a row of /frames (0-based), not the "
                     "trajectory's frame, which is /frames/index at it"});
    file.write("/clusters/table/label", table.label,
               {"1", "the cluster's label in /clusters/labels of its frame"});
    file.write("/clusters/table/size", table.size, {"1", "number of fish in the cluster"});
    file.write("/clusters/table/polarization", table.polarization,
               {"1", "polarization of the cluster"});
    file.write("/clusters/table/speed", table.speed,
               {velocity, "|<v>| of the cluster, the magnitude of its mean velocity"});
    file.write("/clusters/table/heading", table.heading,
               {"rad", "direction of the cluster's mean velocity, atan2(<v_y>, <v_x>)"});
    file.write("/clusters/table/group_length", table.group_length,
               {length, "group length of the cluster (its hull's diameter)"});
    file.write("/clusters/table/xi", table.xi,
               {length, "xi of the cluster's velocity fluctuations" + uncomputed +
                            "; NaN too where C(r) does not cross zero between bins of 10 pairs "
                            "or more"});
    file.write("/clusters/table/xi_speed", table.xi_speed,
               {length, "xi_v of the cluster's speed fluctuations" + uncomputed +
                            "; NaN too where its speed does not fluctuate beyond rounding"});
    // The distributions over the run: frames per cluster count, clusters per size.
    std::int64_t most = 0, largest = 0;
    for (const auto c : series.cluster_count) most = std::max(most, c);
    for (const auto c : table.size) largest = std::max(largest, c);
    std::vector<std::int64_t> count_distribution(std::size_t(most) + 1, 0),
        size_distribution(std::size_t(largest) + 1, 0);
    for (const auto c : series.cluster_count) ++count_distribution[std::size_t(c)];
    for (const auto c : table.size) ++size_distribution[std::size_t(c)];
    file.write("/clusters/count_distribution", count_distribution,
               {"1", "number of analysed frames with k clusters, at index k"});
    file.write("/clusters/size_distribution", size_distribution,
               {"1", "number of clusters of s fish over the analysed frames, at index s"});
  }
  if (o.turn) {
    const std::size_t tn = turn.fish.size(), tm = turn.time.size();
    file.write("/turn/fish", std::vector<std::int64_t>(turn.fish.begin(), turn.fish.end()),
               {"1", "index of each fish of the turn"});
    file.write("/turn/frames", turn.frames,
               {"1", "trajectory frame index of each frame of the turn"});
    file.write("/turn/time", turn.time, {"model time", "time of each frame of the turn"});
    file.write("/turn/curvature", turn.turn.kappa, tn, tm,
               {"1 / model length", "curvature kappa of each fish's path, fish x frame"});
    file.write("/turn/tau", turn.turn.tau, tn, tn,
               {"model time", "delay tau_ij maximising the curvatures' cross-correlation "
                              "(< 0: i turns ahead of j)"});
    file.write("/turn/ahead_of",
               std::vector<std::int64_t>(turn.turn.ahead_of.begin(), turn.turn.ahead_of.end()),
               {"1", "number of fish each fish turns ahead of"});
    file.write("/turn/rank",
               std::vector<std::int64_t>(turn.turn.rank.begin(), turn.turn.rank.end()),
               {"1", "rank of each fish in the turn (1: ahead of the most)"});
    file.write("/turn/turning_time", turn.turn.turning_time,
               {"model time", "absolute turning time of each fish"});
    file.write("/turn/distance", turn.turn.distance,
               {length, "d = sqrt(rank / rho), rho the fish over their hull's area in the turn's "
                        "first frame"});
  }
  file.attribute("/", "format", std::string(analysis_format));
  file.attribute("/", "format_version", analysis_format_version);
  // Every scalar of the summary, options included, as a root attribute of the same name.
  auto attributes = [&](const nlohmann::ordered_json& object, const std::string& prefix) {
    for (const auto& [key, value] : object.items()) {
      if (key == "format" || key == "format_version" || value.is_object()) continue;
      const std::string name = prefix + key;
      if (value.is_string()) file.attribute("/", name, value.get<std::string>());
      else if (value.is_boolean()) file.attribute("/", name, std::int64_t(value.get<bool>()));
      else if (value.is_number_integer()) file.attribute("/", name, value.get<std::int64_t>());
      else if (value.is_null() && is_text_key(key)) file.attribute("/", name, std::string());
      else if (value.is_null()) file.attribute("/", name, nan);
      else file.attribute("/", name, value.get<double>());
    }
  };
  attributes(summary, "");
  attributes(options, "option_");
  // The run as the analysis found it, so that it can be read from any folder, or without the run:
  // its path made absolute beside `source` (as given), and its root attributes under /run.
  file.attribute("/", "source_absolute",
                 std::filesystem::absolute(o.input).lexically_normal().string());
  file.copy_root_attributes(o.input, "/run");
  stop_if_interrupted();
  claimed(out, [&] { file.commit(); return 0; });
  claimed(json_path, [&] { write_text_file(*summary_claim, summary.dump(2) + "\n"); return 0; });
  } catch (const TrajectoryError& e) {  // a frame past the header is damaged
    throw UsageError(e.what());
  } catch (const Interrupted& stop) {
    // The analysis file's temporary is gone with it (its destructor ran on the way here).
    progress.end_line();
    std::fprintf(stderr, "analyze: interrupted by %s; nothing was written\n",
                 stop.signal == SIGTERM ? "SIGTERM" : "SIGINT");
    return 128 + stop.signal;
  }
  if (!o.quiet) {
    if (run_complete)
      std::fprintf(stderr, "analyze: %zu frames of %lld fish; wrote '%s' and '%s'\n", frames,
                   static_cast<long long>(info.N), out.c_str(), json_path.c_str());
    else
      std::fprintf(stderr,
                   "analyze: %zu frames of %lld fish; the run is %s: analysed up to its last "
                   "complete frame, t = %s of T = %s; wrote '%s' and '%s'\n",
                   frames, static_cast<long long>(info.N), run_incomplete,
                   number(times.back()).c_str(), number(info.T).c_str(), out.c_str(),
                   json_path.c_str());
  }
  return 0;
}

}  // namespace shoal::analysis
