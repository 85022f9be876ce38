#pragma once
// The FMM's tree, built on the device: Morton codes of the positions, a deterministic radix sort,
// and the compressed adaptive quadtree, built breadth first from the sorted codes.
//
// A box is a contiguous range [begin, end) of the sorted points, and the smallest Morton cell that
// holds them (so no box has a single child: a chain of one-child cells collapses into one box).
// A box with more than leaf_size points whose codes differ splits into its non-empty quadrants.
#include <cstdint>

#include <Kokkos_Core.hpp>

namespace shoal {

/// Levels of the Morton grid: 30 bits per axis, 60-bit codes.
constexpr int fmm_levels = 30;

KOKKOS_INLINE_FUNCTION std::uint64_t morton_spread(std::uint64_t v) {
  v &= 0xFFFFFFFFull;
  v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
  v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
  v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
  v = (v | (v << 2)) & 0x3333333333333333ull;
  v = (v | (v << 1)) & 0x5555555555555555ull;
  return v;
}

KOKKOS_INLINE_FUNCTION std::uint64_t morton_compact(std::uint64_t v) {
  v &= 0x5555555555555555ull;
  v = (v | (v >> 1)) & 0x3333333333333333ull;
  v = (v | (v >> 2)) & 0x0F0F0F0F0F0F0F0Full;
  v = (v | (v >> 4)) & 0x00FF00FF00FF00FFull;
  v = (v | (v >> 8)) & 0x0000FFFF0000FFFFull;
  v = (v | (v >> 16)) & 0x00000000FFFFFFFFull;
  return v;
}

/// The Morton code of a point at grid coordinates (gx, gy), each clamped to [0, top].
KOKKOS_INLINE_FUNCTION std::uint64_t morton_code(double gx, double gy, std::uint64_t top) {
  std::uint64_t ix = gx <= 0 ? 0 : std::uint64_t(gx);
  std::uint64_t iy = gy <= 0 ? 0 : std::uint64_t(gy);
  ix = ix > top ? top : ix;
  iy = iy > top ? top : iy;
  return morton_spread(ix) | (morton_spread(iy) << 1);
}

/// The smallest and largest of v.
template <class ExecutionSpace, class View>
typename Kokkos::MinMax<double>::value_type fmm_bounds(ExecutionSpace const& space, View const& v) {
  using MinMax = Kokkos::MinMax<double>;
  typename MinMax::value_type bounds;
  Kokkos::parallel_reduce(
      "shoal::fmm::bounds", Kokkos::RangePolicy<ExecutionSpace>(space, 0, v.extent(0)),
      KOKKOS_LAMBDA(const int i, typename MinMax::value_type& r) {
        r.min_val = v(i) < r.min_val ? v(i) : r.min_val;
        r.max_val = v(i) > r.max_val ? v(i) : r.max_val;
      },
      MinMax(bounds));
  return bounds;
}

/// The position of the highest set bit of v != 0.
KOKKOS_INLINE_FUNCTION int highest_bit(std::uint64_t v) {
  int h = 0;
  if (v >> 32) { v >>= 32; h += 32; }
  if (v >> 16) { v >>= 16; h += 16; }
  if (v >> 8) { v >>= 8; h += 8; }
  if (v >> 4) { v >>= 4; h += 4; }
  if (v >> 2) { v >>= 2; h += 2; }
  if (v >> 1) { h += 1; }
  return h;
}

/// The level of the smallest Morton cell that holds both codes (fmm_levels if they are equal).
KOKKOS_INLINE_FUNCTION int common_level(std::uint64_t a, std::uint64_t b) {
  if (a == b) return fmm_levels;
  return (2 * fmm_levels - 1 - highest_bit(a ^ b)) / 2;
}

/// The quadrant (2 y_bit + x_bit) of a code at the split below level `level`.
KOKKOS_INLINE_FUNCTION int quadrant(std::uint64_t code, int level) {
  return int((code >> (2 * (fmm_levels - level - 1))) & 3u);
}

/// \brief A stable LSD radix sort of (key, value) pairs on the low `key_bits` bits of the keys,
/// 8 bits a pass. The points are cut into fixed chunks, each counted and scattered by one thread
/// in its own order, so the result does not depend on the number of threads (and it is a stable
/// sort, so it is unique). keys/values hold the result; the _tmp Views are workspace of the same
/// size; histogram holds at least 256 * ceil(n / radix_sort_chunk) ints.
constexpr int radix_sort_chunk = 2048;

/// With low_bit > 0 it sorts on the bits [low_bit, key_bits) alone.
template <class ExecutionSpace, class MemorySpace>
void radix_sort_pairs(ExecutionSpace const& space, int n, int key_bits,
                      Kokkos::View<std::uint64_t*, MemorySpace>& keys,
                      Kokkos::View<int*, MemorySpace>& values,
                      Kokkos::View<std::uint64_t*, MemorySpace>& keys_tmp,
                      Kokkos::View<int*, MemorySpace>& values_tmp,
                      Kokkos::View<int*, MemorySpace> histogram, int low_bit = 0) {
  constexpr int radix = 256;
  const int chunks = (n + radix_sort_chunk - 1) / radix_sort_chunk;
  for (int shift = low_bit; shift < key_bits; shift += 8) {
    auto k_in = keys;
    auto v_in = values;
    auto k_out = keys_tmp;
    auto v_out = values_tmp;
    Kokkos::parallel_for(
        "shoal::fmm::radix_count", Kokkos::RangePolicy<ExecutionSpace>(space, 0, chunks),
        KOKKOS_LAMBDA(const int c) {
          int count[radix];
          for (int d = 0; d < radix; ++d) count[d] = 0;
          const int first = c * radix_sort_chunk;
          const int last = first + radix_sort_chunk < n ? first + radix_sort_chunk : n;
          for (int i = first; i < last; ++i) ++count[int((k_in(i) >> shift) & 255u)];
          for (int d = 0; d < radix; ++d) histogram(d * chunks + c) = count[d];
        });
    Kokkos::parallel_scan(
        "shoal::fmm::radix_scan", Kokkos::RangePolicy<ExecutionSpace>(space, 0, radix * chunks),
        KOKKOS_LAMBDA(const int i, int& sum, const bool final) {
          const int h = histogram(i);
          if (final) histogram(i) = sum;
          sum += h;
        });
    Kokkos::parallel_for(
        "shoal::fmm::radix_scatter", Kokkos::RangePolicy<ExecutionSpace>(space, 0, chunks),
        KOKKOS_LAMBDA(const int c) {
          int offset[radix];
          for (int d = 0; d < radix; ++d) offset[d] = histogram(d * chunks + c);
          const int first = c * radix_sort_chunk;
          const int last = first + radix_sort_chunk < n ? first + radix_sort_chunk : n;
          for (int i = first; i < last; ++i) {
            const std::uint64_t k = k_in(i);
            const int at = offset[int((k >> shift) & 255u)]++;
            k_out(at) = k;
            v_out(at) = v_in(i);
          }
        });
    std::swap(keys, keys_tmp);
    std::swap(values, values_tmp);
  }
}

/// \brief radix_sort_pairs on all key_bits bits, in half the passes where the keys are spread:
/// first on their high 32 bits alone, then each run of keys that share those bits (points in
/// one cell of a 65536th of the bounding square: few, and short) by an insertion sort on the
/// whole key. Both sorts are stable, so the result is radix_sort_pairs' on all the bits, the
/// same pairs in the same order. A run longer than long_run (points crowded into one such cell)
/// has the low bits' passes instead.
template <class ExecutionSpace, class MemorySpace>
void radix_sort_pairs_high_first(ExecutionSpace const& space, int n, int key_bits,
                                 Kokkos::View<std::uint64_t*, MemorySpace>& keys,
                                 Kokkos::View<int*, MemorySpace>& values,
                                 Kokkos::View<std::uint64_t*, MemorySpace>& keys_tmp,
                                 Kokkos::View<int*, MemorySpace>& values_tmp,
                                 Kokkos::View<int*, MemorySpace> histogram) {
  constexpr int high_bits = 32, long_run = 256;
  const int low = key_bits > high_bits ? key_bits - high_bits : 0;
  radix_sort_pairs<ExecutionSpace, MemorySpace>(space, n, key_bits, keys, values, keys_tmp,
                                                values_tmp, histogram, low);
  if (low == 0) return;
  auto k = keys;
  auto v = values;
  // A run starts where the high bits change: its length at its start (0 elsewhere, in the free
  // workspace values_tmp, so that each insertion sort below reads its own run alone), and the
  // longest.
  auto run = values_tmp;
  int longest = 0;
  Kokkos::parallel_reduce(
      "shoal::fmm::sort_runs", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i, int& most) {
        const std::uint64_t head = k(i) >> low;
        if (i > 0 && (k(i - 1) >> low) == head) {
          run(i) = 0;
          return;
        }
        int j = i + 1;
        while (j < n && (k(j) >> low) == head) ++j;
        run(i) = j - i;
        most = j - i > most ? j - i : most;
      },
      Kokkos::Max<int>(longest));
  if (longest <= 1) return;
  if (longest > long_run) {
    // the low passes, then the high ones again: the stable sort on every bit
    radix_sort_pairs<ExecutionSpace, MemorySpace>(space, n, low, keys, values, keys_tmp,
                                                  values_tmp, histogram);
    radix_sort_pairs<ExecutionSpace, MemorySpace>(space, n, key_bits, keys, values, keys_tmp,
                                                  values_tmp, histogram, low);
    return;
  }
  Kokkos::parallel_for(
      "shoal::fmm::sort_run", Kokkos::RangePolicy<ExecutionSpace>(space, 0, n),
      KOKKOS_LAMBDA(const int i) {
        const int end = i + run(i);  // run(i) < 2: no run of two or more starts here
        for (int j = i + 1; j < end; ++j) {
          const std::uint64_t key = k(j);
          const int value = v(j);
          int at = j;
          for (; at > i && k(at - 1) > key; --at) {  // stable: equal keys keep their order
            k(at) = k(at - 1);
            v(at) = v(at - 1);
          }
          k(at) = key;
          v(at) = value;
        }
      });
}

}  // namespace shoal
