#pragma once
// The trajectory's layout (trajectory.hpp) as its writer, checkpoints and reader share it: the
// names and shapes of /frames and /checkpoint, opening a file for reading or for writing (through
// the ordered driver), the /frames datasets opened and checked, and the errors of the public
// calls. Private to src/io. The kill-safety design these follow is in trajectory_writer.cpp.
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "shoal/io/hdf5_support.hpp"
#include "shoal/io/trajectory.hpp"

namespace shoal::detail {

/// Runs body, turning a Problem into a TrajectoryError that names the action and the file.
template <class Body>
auto guarded(const char* action, const std::string& path, Body&& body) {
  const QuietHdf5 quiet;
  try {
    return body();
  } catch (const Problem& problem) {
    throw TrajectoryError(std::string("cannot ") + action + " trajectory '" + path +
                          "': " + problem.what());
  }
}

// ---- names and shapes ---------------------------------------------------------------------------

inline constexpr const char* frames_group = "/frames";
inline constexpr const char* checkpoint_group = "/checkpoint";
inline constexpr std::array<const char*, 2> slot_names = {"slot0", "slot1"};
inline constexpr std::array<const char*, 3> coordinate_names = {"x", "y", "theta"};  // F x N each

inline std::string frames_path(const char* name) {
  return std::string(frames_group) + "/" + name;
}

/// The three coordinate arrays of a state, in the order of coordinate_names.
inline std::array<const std::vector<double>*, 3> coordinates(const HostState& s) {
  return {&s.x, &s.y, &s.theta};
}
inline std::array<std::vector<double>*, 3> coordinates(HostState& s) {
  return {&s.x, &s.y, &s.theta};
}

/// The state's number of swimmers; fails if its x, y and theta differ in length.
std::size_t checked_size(const HostState& s);

/// The /frames datasets, in one order used everywhere: the 1-D series, then the F x N coordinates.
struct FrameDataset {
  const char* name;
  std::size_t rank;
  const char* units;  // "model length" = U / attraction rate, "model time" = 1 / attraction rate
  const char* description;
};
inline constexpr std::array<FrameDataset, 6> frame_datasets = {{
    {"step", 1, "1", "step number of each frame (time = step * dt)"},
    {"time", 1, "model time", "time of each frame"},
    {"polarization", 1, "1", "polarization P = |sum of headings| / N of each frame"},
    {"x", 2, "model length", "x position of each swimmer, frame x swimmer"},
    {"y", 2, "model length", "y position of each swimmer, frame x swimmer"},
    {"theta", 2, "rad", "heading angle of each swimmer in (-pi, pi], frame x swimmer"},
}};
inline constexpr std::size_t step_index = 0, time_index = 1, polarization_index = 2, x_index = 3;

// ---- files --------------------------------------------------------------------------------------

/// Opens a trajectory read-only (H5F_ACC_RDONLY) or for writing (H5F_ACC_RDWR, through the
/// ordered driver), failing with what is wrong with the path first (missing, not HDF5, ...).
Id open_file(const std::string& path, unsigned flags);

/// Flushes a file open for writing: through the ordered driver, every write reaches the disk.
void flush(hid_t file);

/// Flushes and closes a file that was written; every other handle into it must be closed already,
/// or the close (and its errors) would be deferred until they are.
void finish_writing(Id& file);

// ---- /frames ------------------------------------------------------------------------------------

/// Which /frames datasets a reader needs.
enum class FramesUse {
  all,   // a shoal trajectory: all six
  init,  // a starting state: x, y, theta, and step and time if present (a hand-made file will do)
};

/// The /frames datasets, open, with their shapes and types checked, and the number of complete
/// frames: the least length over them, less a last frame that a kill left out of a chunk index.
struct Frames {
  std::array<Id, frame_datasets.size()> datasets;  // a dataset not used stays closed (get() < 0)
  hsize_t swimmers = 0;                            // N
  hsize_t count = 0;

  hid_t operator[](std::size_t i) const { return datasets[i].get(); }
};

Frames open_frames(hid_t file, FramesUse use = FramesUse::all);

// ---- /checkpoint (checkpoints.cpp) ----------------------------------------------------------------

/// Creates /checkpoint with its two slots for n swimmers, empty (their checksums do not hold).
void create_checkpoint_slots(hid_t file, hsize_t n);

/// Writes a checkpoint into slot 0 or 1: the data first, flushed, then the checksum.
void write_slot(hid_t file, std::size_t slot, const Checkpoint& checkpoint);

}  // namespace shoal::detail
