#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shoal {

/// \brief A school's state on the host: what a frame, a checkpoint or an initial condition holds.
/// theta is wrapped to (-pi, pi]; time is step * dt.
struct HostState {
  std::vector<double> x, y, theta;
  std::int64_t step = 0;
  double time = 0.0;

  std::size_t size() const { return x.size(); }
};

}  // namespace shoal
