#include "sarbench/maps/bit_grid.hpp"

#include <gtest/gtest.h>

#include "sarbench/core/rng.hpp"

namespace sarbench::maps {
namespace {

TEST(BitGrid, SetGetAndCount) {
  BitGrid b(Index3(130, 3, 2));
  EXPECT_EQ(b.words_per_row(), 3);
  b.set(0, 0, 0, true);
  b.set(129, 2, 1, true);
  b.set(64, 1, 1, true);
  EXPECT_TRUE(b.get(0, 0, 0));
  EXPECT_TRUE(b.get(129, 2, 1));
  EXPECT_TRUE(b.get(64, 1, 1));
  EXPECT_FALSE(b.get(63, 1, 1));
  EXPECT_EQ(b.count(), 3);
  b.set(64, 1, 1, false);
  EXPECT_EQ(b.count(), 2);
}

TEST(BitGrid, FullGridHasNoPaddingBits) {
  const BitGrid b(Index3(70, 2, 2), true);
  EXPECT_EQ(b.count(), 70 * 4);
}

TEST(BitGrid, SetRunMatchesSingleBits) {
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + static_cast<int>(rng.below(200));
    BitGrid a(Index3(w, 1, 1)), b(Index3(w, 1, 1));
    const int x0 = static_cast<int>(rng.below(w)), x1 = x0 + static_cast<int>(rng.below(w - x0 + 1));
    a.set_run(x0, x1, 0, 0);
    for (int x = x0; x < x1; ++x) b.set(x, 0, 0, true);
    ASSERT_EQ(a, b) << "w=" << w << " run " << x0 << ".." << x1;
  }
}

TEST(BitGrid, Get3AcrossWordBoundaries) {
  BitGrid b(Index3(200, 1, 1));
  Rng rng(5);
  for (int x = 0; x < 200; ++x) b.set(x, 0, 0, rng.below(2) == 1);
  for (int x = 1; x < 199; ++x) {
    const std::uint32_t expect =
        (b.get(x - 1, 0, 0) ? 1U : 0U) | (b.get(x, 0, 0) ? 2U : 0U) | (b.get(x + 1, 0, 0) ? 4U : 0U);
    ASSERT_EQ(b.get3(x, 0, 0), expect) << "x=" << x;
  }
}

TEST(BitGrid, Get3x3x3MatchesGetAcrossWordBoundaries) {
  BitGrid b(Index3(140, 5, 4));  // three words per row
  Rng rng(9);
  for (int z = 0; z < 4; ++z)
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 140; ++x) b.set(x, y, z, rng.below(2) == 1);
  for (int z = 1; z < 3; ++z)
    for (int y = 1; y < 4; ++y)
      for (int x = 1; x < 139; ++x) {
        std::uint32_t expect = 0;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
              if (b.get(x + dx, y + dy, z + dz)) expect |= 1U << ((dx + 1) + 3 * (dy + 1) + 9 * (dz + 1));
        ASSERT_EQ(b.get3x3x3(x, y, z), expect) << x << "," << y << "," << z;
      }
}

}  // namespace
}  // namespace sarbench::maps
