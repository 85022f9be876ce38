#include "shoal/core/initial_condition.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "kernels/random.hpp"
#include "kernels/update.hpp"

namespace shoal {

HostState disk_initial_state(std::int64_t n, std::uint64_t seed, bool aligned) {
  constexpr double pi = 3.141592653589793238462643383279502884;
  const double radius = std::sqrt(double(n) / pi);
  HostState s;
  s.x.resize(n);
  s.y.resize(n);
  s.theta.resize(n);
  for (std::int64_t i = 0; i < n; ++i) {
    const double r = radius * std::sqrt(uniform_draw(seed, 0, i));
    const double phi = 2.0 * pi * uniform_draw(seed, 1, i);
    s.x[i] = r * std::cos(phi);
    s.y[i] = r * std::sin(phi);
    // Counter-based draws: skipping the headings' stream leaves the positions as they are.
    s.theta[i] = aligned ? 0.0 : wrap_angle(2.0 * pi * uniform_draw(seed, 2, i));
  }
  return s;
}

std::string check_initial_state(const HostState& s) {
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.theta.size() != n) return "x, y and theta differ in length";
  if (const std::int64_t i = first_non_finite(s); i >= 0) {
    return "swimmer " + std::to_string(i) + " has a non-finite position or heading";
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](std::size_t i) { return std::make_pair(s.x[i], s.y[i]); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < n; ++k) {
    if (key(order[k]) == key(order[k - 1])) {
      const auto [a, b] = std::minmax(order[k - 1], order[k]);
      return "swimmers " + std::to_string(a) + " and " + std::to_string(b) +
             " are at the same position (the flow is singular there)";
    }
  }
  return "";
}

}  // namespace shoal
