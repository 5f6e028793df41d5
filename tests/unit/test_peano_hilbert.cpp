#include <gtest/gtest.h>

#include <random>
#include <set>

#include "virial/domain/peano_hilbert.hpp"

using namespace virial;

TEST(PeanoHilbert, CellOfKeyInvertsKeyOfCell) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint32_t> cell(0, kHilbertCells - 1);
  for (int n = 0; n < 100000; ++n) {
    std::uint32_t x = cell(rng), y = cell(rng), z = cell(rng);
    auto back = hilbert_cell(hilbert_key(x, y, z));
    ASSERT_EQ(back[0], x);
    ASSERT_EQ(back[1], y);
    ASSERT_EQ(back[2], z);
  }
}

TEST(PeanoHilbert, ConsecutiveKeysAreNeighbouringCells) {
  // The defining property of the curve: key k and k+1 are face neighbours.
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::uint64_t> key((std::uint64_t{1} << 63) - 1);
  for (int run = 0; run < 64; ++run) {
    std::uint64_t start = key(rng) - 5000;
    auto previous = hilbert_cell(start);
    for (std::uint64_t k = start + 1; k < start + 4096; ++k) {
      auto cell = hilbert_cell(k);
      long distance = 0;
      for (int d = 0; d < 3; ++d) distance += std::labs(static_cast<long>(cell[d]) - static_cast<long>(previous[d]));
      ASSERT_EQ(distance, 1) << "keys " << k - 1 << " and " << k;
      previous = cell;
    }
  }
}

TEST(PeanoHilbert, KeysCoverTheCubeOnceAtCoarseLevel) {
  // Top 3 levels (512 cells): the curve visits every cell once, and the 8 children of a
  // cell occupy one contiguous key range.
  std::set<std::uint64_t> prefixes;
  const int shift = 3 * (kHilbertBits - 3);
  const std::uint32_t step = kHilbertCells / 8;
  for (std::uint32_t i = 0; i < 8; ++i)
    for (std::uint32_t j = 0; j < 8; ++j)
      for (std::uint32_t k = 0; k < 8; ++k) prefixes.insert(hilbert_key(i * step, j * step, k * step) >> shift);
  EXPECT_EQ(prefixes.size(), 512u);
  EXPECT_EQ(*prefixes.rbegin(), 511u);
}

TEST(PeanoHilbert, MappingClampsToTheCube) {
  HilbertMapping m{{0, 0, 0}, 2.0};
  EXPECT_EQ(m.key({0, 0, 0}), hilbert_key(0, 0, 0));
  EXPECT_EQ(m.key({2.0, 2.0, 2.0}), hilbert_key(kHilbertCells - 1, kHilbertCells - 1, kHilbertCells - 1));
  EXPECT_EQ(m.key({1.0, 0.5, 0.0}), hilbert_key(kHilbertCells / 2, kHilbertCells / 4, 0));
}
