#pragma once
// The noise: a counter-based generator (Philox-4x32-10, Salmon et al. 2011), keyed on the run's
// seed and counted by (swimmer, step), so that a draw does not depend on which thread or which
// backend makes it.
#include <cmath>
#include <cstdint>

#include <Kokkos_Core.hpp>

namespace shoal {

struct Philox4x32 {
  std::uint32_t v[4];
};

KOKKOS_INLINE_FUNCTION void mulhilo32(std::uint32_t a, std::uint32_t b, std::uint32_t& hi,
                                      std::uint32_t& lo) {
  const std::uint64_t product = std::uint64_t(a) * std::uint64_t(b);
  hi = std::uint32_t(product >> 32);
  lo = std::uint32_t(product);
}

/// Philox-4x32 with 10 rounds: the counter `ctr` encrypted under the key (k0, k1).
KOKKOS_INLINE_FUNCTION Philox4x32 philox4x32_10(Philox4x32 ctr, std::uint32_t k0,
                                                std::uint32_t k1) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
    std::uint32_t hi0, lo0, hi1, lo1;
    mulhilo32(0xD2511F53u, ctr.v[0], hi0, lo0);
    mulhilo32(0xCD9E8D57u, ctr.v[2], hi1, lo1);
    ctr = Philox4x32{{hi1 ^ ctr.v[1] ^ k0, lo1, hi0 ^ ctr.v[3] ^ k1, lo0}};
  }
  return ctr;
}

/// A standard normal draw for (seed, step, swimmer): Box-Muller on two 53-bit uniforms.
KOKKOS_INLINE_FUNCTION double normal_draw(std::uint64_t seed, std::int64_t step,
                                          std::int64_t swimmer) {
  const std::uint64_t s = std::uint64_t(step);
  const std::uint64_t i = std::uint64_t(swimmer);
  const Philox4x32 r =
      philox4x32_10(Philox4x32{{std::uint32_t(i), std::uint32_t(i >> 32), std::uint32_t(s),
                                std::uint32_t(s >> 32)}},
                    std::uint32_t(seed), std::uint32_t(seed >> 32));
  constexpr double two_pow_minus_53 = 1.0 / 9007199254740992.0;
  const std::uint64_t a = (std::uint64_t(r.v[0]) << 32 | r.v[1]) >> 11;
  const std::uint64_t b = (std::uint64_t(r.v[2]) << 32 | r.v[3]) >> 11;
  const double u1 = double(a + 1) * two_pow_minus_53;  // (0, 1]: log is finite
  const double u2 = double(b) * two_pow_minus_53;      // [0, 1)
  constexpr double two_pi = 6.283185307179586476925286766559;
  return ::sqrt(-2.0 * ::log(u1)) * ::cos(two_pi * u2);
}

/// A uniform draw in [0, 1) for (seed, stream, index): used for the initial condition.
KOKKOS_INLINE_FUNCTION double uniform_draw(std::uint64_t seed, std::uint32_t stream,
                                           std::int64_t index) {
  const std::uint64_t i = std::uint64_t(index);
  const Philox4x32 r = philox4x32_10(
      Philox4x32{{std::uint32_t(i), std::uint32_t(i >> 32), 0u, 0x80000000u | stream}},
      std::uint32_t(seed), std::uint32_t(seed >> 32));
  const std::uint64_t a = (std::uint64_t(r.v[0]) << 32 | r.v[1]) >> 11;
  return double(a) * (1.0 / 9007199254740992.0);
}

}  // namespace shoal
