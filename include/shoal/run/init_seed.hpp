#pragma once
// The seed policy of `shoal run` for a run started from a file (--init) given no --seed. Inline,
// a pure function of two numbers, so that whoever checks a file's seed_origin "derived" (the
// tests, a reader of old runs) computes it without linking the run loop.
#include <cstdint>

namespace shoal {

/// The seed of a run from --init given no --seed: fresh noise, reproducibly, a SplitMix64 hash of
/// the source's seed (1 where it has none) and step, so that the new run does not replay the
/// noise that its source drew from the same seed.
inline std::uint64_t init_seed_for(std::uint64_t source_seed, std::int64_t source_step) {
  // SplitMix64's finaliser (Steele, Lea and Flood 2014), applied twice.
  const auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  return mix(source_seed ^ mix(static_cast<std::uint64_t>(source_step)));
}

}  // namespace shoal
