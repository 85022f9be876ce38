#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <unistd.h>

#include "shoal/io/trajectory.hpp"

namespace shoal::fuzz {

namespace {
struct Scratch {
  std::map<std::string, std::string> paths;
  ~Scratch() {
    for (const auto& [suffix, path] : paths) std::remove(path.c_str());
  }
};
}  // namespace

const std::string& scratch_path(const std::string& suffix) {
  static Scratch scratch;
  auto [it, fresh] = scratch.paths.try_emplace(suffix);
  if (fresh) {
    const char* folder = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    it->second = std::string(folder) + "/shoal-fuzz-" + std::to_string(getpid()) + suffix;
  }
  return it->second;
}

void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

void write_valid_trajectory(const std::string& path) {
  RunInfo info;
  info.N = 3;
  info.seed = 7;
  info.shoal_version = "fuzz";
  info.save_every = 1;
  info.checkpoint_every = 1;
  info.T = 0.03;
  info.flow = "direct";
  info.flow_tol = 1e-10;
  info.delaunay = "repair";
  HostState s;
  s.x = {0.0, 1.0, 0.5};
  s.y = {0.0, 0.0, 1.0};
  s.theta = {0.1, -0.2, 3.0};
  create_trajectory(path, info, s, 0.5, /*overwrite=*/true);
  for (int k = 1; k <= 2; ++k) {
    for (double& x : s.x) x += 0.01;
    s.step = k;
    s.time = 0.01 * k;
    append_frame(path, s, 0.5 + 0.1 * k);
  }
  write_checkpoint(path, Checkpoint{s, 3});
}

}  // namespace shoal::fuzz
