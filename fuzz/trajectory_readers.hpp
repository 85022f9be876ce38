#pragma once
// Every public way of reading a trajectory, each of which must return or throw TrajectoryError.
#include <algorithm>
#include <cstdint>
#include <string>

#include "shoal/io/trajectory.hpp"

namespace shoal::fuzz {

template <class Body>
void refused_cleanly(Body&& body) {
  try {
    body();
  } catch (const TrajectoryError&) {
  }
}

inline void read_every_way(const std::string& path) {
  refused_cleanly([&] { read_run_info(path); });
  refused_cleanly([&] { count_frames(path); });
  refused_cleanly([&] { read_checkpoint(path); });
  refused_cleanly([&] { read_last_frame(path); });
  refused_cleanly([&] {
    const TrajectoryReader reader(path);
    reader.times();
    const std::int64_t frames = reader.frame_count();
    for (std::int64_t f = 0; f < std::min<std::int64_t>(frames, 4); ++f) reader.frame(f);
    if (frames > 0) reader.frame(frames - 1);
  });
}

}  // namespace shoal::fuzz
