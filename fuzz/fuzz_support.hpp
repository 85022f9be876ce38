#pragma once
// What the fuzz targets share: a scratch file per process (the readers take paths), and the
// small valid trajectory that seeds the trajectory fuzzers.
#include <cstddef>
#include <cstdint>
#include <string>

namespace shoal::fuzz {

/// A path of this process's own, under /dev/shm where there is one (no disk writes), ending in
/// `suffix`; removed when the process exits.
const std::string& scratch_path(const std::string& suffix);

/// Writes size bytes to path (replacing it); aborts if it cannot.
void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size);

/// A small valid trajectory at path: N = 3, three frames, the checkpoint of the last, as
/// `shoal run` writes one.
void write_valid_trajectory(const std::string& path);

}  // namespace shoal::fuzz
