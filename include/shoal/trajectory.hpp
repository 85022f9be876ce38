#pragma once
/// The trajectory file (HDF5), layout version 1:
///   root attributes  format = "shoal-trajectory", format_version = 1, N, I_a, I_n, I_f, gamma, dt,
///                    seed, shoal_version, save_every, checkpoint_every, T, and where
///                    written (files from before they were added lack them) flow ("direct" or
///                    "fmm"), flow_tol, delaunay ("repair" or "rebuild")
///   /frames/step (F, int64), /frames/time (F, float64), /frames/x, /frames/y, /frames/theta
///                    (F x N, float64, chunked, extendible along F), /frames/polarization (F)
///   /checkpoint      what a bit-exact restart needs (two slots written in turn, each with a
///                    checksum, so that a kill while one is written leaves the other intact)
/// The file is open for writing only while a frame or a checkpoint is appended and is closed in
/// between, and it is written through a file driver that orders HDF5's metadata writes
/// (src/ordered_file_driver.cpp), so that a run killed at any moment leaves a readable file.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "shoal/parameters.hpp"
#include "shoal/state.hpp"

namespace shoal {

inline constexpr const char* trajectory_format = "shoal-trajectory";
inline constexpr std::int64_t trajectory_format_version = 1;

/// A file that is missing, not HDF5, not a shoal trajectory, or malformed. what() names the file
/// and the problem.
struct TrajectoryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// \brief The root attributes of a trajectory.
struct RunInfo {
  std::int64_t N = 0;
  ModelParameters params;
  std::uint64_t seed = 1;
  std::string shoal_version;
  std::int64_t save_every = 1;        // attribute save_every: steps between frames
  std::int64_t checkpoint_every = 1;  // attribute checkpoint_every: steps between checkpoints
  double T = 0.0;                     // attribute T: the end time the run was started with
  // How the run sums the flow: "direct" or "fmm" (`--flow auto` resolved for N) at flow_tol
  // (which only the FMM reads), and how it finds neighbours ("repair" or "rebuild": the same
  // numbers). Empty in files that predate them; then they are neither written nor checked.
  std::string flow;
  double flow_tol = 0.0;
  std::string delaunay;
};

struct Checkpoint {
  HostState state;             // the state after state.step steps
  std::int64_t frame_count = 0;  // frames in the file when it was taken
};

/// Creates a trajectory at path whose frame 0 is `initial`. It is written under a temporary name
/// and renamed into place, so a file at path is never half-made. Throws TrajectoryError if path
/// exists and overwrite is false.
void create_trajectory(const std::string& path, const RunInfo& info, const HostState& initial,
                       double polarization, bool overwrite);

/// Appends one frame (extends every /frames dataset by one), flushes and closes the file.
void append_frame(const std::string& path, const HostState& state, double polarization);

/// Writes a checkpoint into the older of the two slots.
void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);

/// Checks format and format_version and reads the root attributes.
RunInfo read_run_info(const std::string& path);

/// The newest checkpoint whose checksum holds. Throws TrajectoryError if there is none.
Checkpoint read_checkpoint(const std::string& path);

/// The number of complete frames: the least length over the /frames datasets, less any trailing
/// frame whose data a killed append did not reach.
std::int64_t count_frames(const std::string& path);

/// Cuts every /frames dataset to frame_count frames (a restart recomputes the rest).
void truncate_frames(const std::string& path, std::int64_t frame_count);

/// Sets the root attribute T (a restart that runs to a new end time).
void set_end_time(const std::string& path, double T);

/// The last complete frame, for --init. Needs only /frames/x, /frames/y, /frames/theta (step and
/// time are read when present). Throws TrajectoryError on a missing or malformed file.
HostState read_last_frame(const std::string& path);

/// \brief Reads a trajectory frame by frame, read-only (the analyses): the file is opened once,
/// checked as read_run_info does, and never written.
class TrajectoryReader {
 public:
  explicit TrajectoryReader(const std::string& path);  // throws TrajectoryError
  ~TrajectoryReader();
  TrajectoryReader(TrajectoryReader&&) noexcept;
  TrajectoryReader& operator=(TrajectoryReader&&) noexcept;

  const std::string& path() const;
  const RunInfo& info() const;
  /// Complete frames (as count_frames), and the length of the datasets, larger when a killed
  /// append left a last frame incomplete.
  std::int64_t frame_count() const;
  std::int64_t stored_frames() const;
  /// Frame `index` < frame_count(): step, time, x, y, theta. Throws TrajectoryError.
  HostState frame(std::int64_t index) const;
  /// /frames/time of the complete frames.
  std::vector<double> times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal
