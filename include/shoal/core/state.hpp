#pragma once
#include <cmath>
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

/// The first swimmer whose position or heading is NaN or infinite, or -1 if there is none.
inline std::int64_t first_non_finite(const HostState& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.theta[i])) {
      return std::int64_t(i);
    }
  }
  return -1;
}

}  // namespace shoal
