// A school of 64 swimmers stepped 20 times on the host, its trajectory written every 5 steps and
// read back, and its last frame clustered: the least a program of one's own needs of the model
// (shoal::core), the trajectory file (shoal::io) and the measures (shoal::analysis).
//   school OUT.h5
#include <cstdio>
#include <string>

#include <Kokkos_Core.hpp>

#include "shoal/analysis/hdbscan.hpp"
#include "shoal/core/initial_condition.hpp"
#include "shoal/core/simulation.hpp"
#include "shoal/io/trajectory.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: school OUT.h5\n");
    return 2;
  }
  const std::string out = argv[1];
  Kokkos::ScopeGuard guard(argc, argv);
  using Space = Kokkos::DefaultHostExecutionSpace;

  shoal::RunInfo info;
  info.N = 64;
  info.seed = 7;
  info.save_every = 5;
  info.checkpoint_every = 5;
  info.T = 20 * info.params.dt;
  info.shoal_version = "consumer";
  const shoal::HostState initial = shoal::disk_initial_state(info.N, info.seed);
  shoal::Simulation<Space> school(Space(), info.params, info.seed, initial);
  shoal::create_trajectory(out, info, initial, school.polarization(), /*overwrite=*/true);
  for (int s = 1; s <= 20; ++s) {
    school.step();
    if (s % info.save_every == 0) shoal::append_frame(out, school.state(), school.polarization());
  }

  // The file holds frames 0, 5, 10, 15, 20, the last equal to the school's state bit for bit.
  shoal::TrajectoryReader reader(out);
  const shoal::HostState last = school.state();
  const shoal::HostState read = reader.frame(reader.frame_count() - 1);
  if (reader.frame_count() != 5 || read.step != 20 || read.x != last.x || read.y != last.y ||
      read.theta != last.theta) {
    std::fprintf(stderr, "school: %s does not hold the run (%lld frames)\n", out.c_str(),
                 static_cast<long long>(reader.frame_count()));
    return 1;
  }
  const shoal::analysis::Clustering clusters = shoal::analysis::hdbscan(read.x, read.y, {});
  std::printf("school: %lld frames, P = %.6f, %d clusters\n",
              static_cast<long long>(reader.frame_count()), school.polarization(), clusters.count);
  return 0;
}
