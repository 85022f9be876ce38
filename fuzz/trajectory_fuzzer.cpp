// libFuzzer target: the bytes of a trajectory file (seeded by valid files, so the mutations are
// damaged files: truncated, bytes flipped, runs inserted or removed), read by every reader that
// `shoal run --init/--restart` and `shoal analyze` use. Each must return or throw TrajectoryError
// (exit 2 at the command line); any other exception escapes and is reported as a crash.
#include <cstdint>

#include "fuzz_support.hpp"
#include "trajectory_readers.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = shoal::fuzz::scratch_path(".h5");
  shoal::fuzz::write_bytes(path, data, size);
  shoal::fuzz::read_every_way(path);
  return 0;
}
