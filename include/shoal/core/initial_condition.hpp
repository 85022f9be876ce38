#pragma once
#include <cstdint>
#include <string>

#include "shoal/core/state.hpp"

namespace shoal {

/// \brief The default start (MODEL.md §2): positions uniform in the disk of radius sqrt(N/pi)
/// (density 1, centred at 0), headings uniform, all drawn from `seed`. `aligned`: every heading
/// 0, the positions the same draws (so the same positions as the random start of that seed).
HostState disk_initial_state(std::int64_t n, std::uint64_t seed, bool aligned = false);

/// An empty string if the state can start a run; otherwise what is wrong with it (a non-finite
/// value, two swimmers at the same position, sizes that disagree).
std::string check_initial_state(const HostState& state);

}  // namespace shoal
