// The counter-based generator: Philox-4x32-10's published known-answer vectors (Random123's
// kat_vectors), and the statistics of the normal draws built on it.
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "kernels/random.hpp"

namespace shoal {
namespace {

TEST(Random, philox_matches_known_answers) {
  const Philox4x32 zero = philox4x32_10(Philox4x32{{0, 0, 0, 0}}, 0, 0);
  EXPECT_EQ(zero.v[0], 0x6627e8d5u);
  EXPECT_EQ(zero.v[1], 0xe169c58du);
  EXPECT_EQ(zero.v[2], 0xbc57ac4cu);
  EXPECT_EQ(zero.v[3], 0x9b00dbd8u);
  const Philox4x32 ones =
      philox4x32_10(Philox4x32{{~0u, ~0u, ~0u, ~0u}}, ~0u, ~0u);
  EXPECT_EQ(ones.v[0], 0x408f276du);
  EXPECT_EQ(ones.v[1], 0x41c83b0eu);
  EXPECT_EQ(ones.v[2], 0xa20bc7c6u);
  EXPECT_EQ(ones.v[3], 0x6d5451fdu);
  const Philox4x32 digits = philox4x32_10(
      Philox4x32{{0x243f6a88u, 0x85a308d3u, 0x13198a2eu, 0x03707344u}}, 0xa4093822u, 0x299f31d0u);
  EXPECT_EQ(digits.v[0], 0xd16cfe09u);
  EXPECT_EQ(digits.v[1], 0x94fdccebu);
  EXPECT_EQ(digits.v[2], 0x5001e420u);
  EXPECT_EQ(digits.v[3], 0x24126ea1u);
}

TEST(Random, normal_draws_have_the_moments_of_a_standard_normal) {
  const int n = 1 << 20;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int k = 0; k < n; ++k) {
    const double z = normal_draw(1, k / 1000, k % 1000);
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
  }
  // Five standard errors: sd(mean) = 1/sqrt(n), sd(var) = sqrt(2/n), sd(m4) = sqrt(96/n).
  EXPECT_NEAR(sum / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(sum2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(sum4 / n, 3.0, 5 * std::sqrt(96.0 / n));
}

TEST(Random, draws_differ_between_seeds_steps_and_swimmers) {
  const double base = normal_draw(1, 5, 9);
  EXPECT_NE(base, normal_draw(2, 5, 9));
  EXPECT_NE(base, normal_draw(1, 6, 9));
  EXPECT_NE(base, normal_draw(1, 5, 10));
  EXPECT_EQ(base, normal_draw(1, 5, 9));
}

TEST(Random, uniform_draws_are_uniform) {
  const int n = 1 << 18, bins = 16;
  std::vector<int> count(bins, 0);
  for (int k = 0; k < n; ++k) {
    const double u = uniform_draw(3, 1, k);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++count[int(u * bins)];
  }
  // Chi-squared with 15 degrees of freedom: 37.7 is its 0.999 quantile.
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / bins) * double(c - n / bins) / (n / bins);
  EXPECT_LT(chi2, 37.7);
}

}  // namespace
}  // namespace shoal
