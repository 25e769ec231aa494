// The grid engine's open list (private to planners/): the radix heap must pop exactly in (f, tie) order,
// the entry pushed last first among equal (f, tie), whatever the sizes of its plateaus.
#include "planners/src/grid_engine.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>

namespace sarbench::planners::detail {
namespace {

TEST(RadixHeap, PopsInFThenTieOrderLastPushedFirst) {
  std::mt19937 rng(7);
  for (const int plateau : {1, 20, 100, 1000, 3000}) {  // entries per f value: each sort of a batch
    RadixHeap heap;
    // Reference: (f, tie, -push index) ascending; slot = push index.
    std::set<std::tuple<double, float, std::int64_t>> ref;
    std::uint32_t pushed = 0;
    double last_f = 0.0;
    const auto push = [&](double f, float tie) {
      heap.push(OpenEntry{f, tie, pushed});
      ref.emplace(f, tie, -static_cast<std::int64_t>(pushed));
      ++pushed;
    };
    for (int k = 0; k < 5 * plateau; ++k)
      push(1.0 + std::uniform_int_distribution<int>(0, 4)(rng) * 0.25,
           static_cast<float>(-std::uniform_int_distribution<int>(0, 3000)(rng) / 7.0));  // every byte varies
    while (!ref.empty()) {
      ASSERT_FALSE(heap.empty());
      const OpenEntry top = heap.top();
      const auto [f, tie, neg_index] = *ref.begin();  // a copy: the entry is erased below
      ASSERT_EQ(top.f, f);
      ASSERT_EQ(top.tie, tie);
      ASSERT_EQ(top.slot, static_cast<std::uint32_t>(-neg_index)) << "plateau " << plateau;
      heap.pop();
      ref.erase(ref.begin());
      last_f = f;
      // Monotone pushes, as A* with a consistent heuristic makes them: some on the current plateau.
      if (pushed < 20u * static_cast<std::uint32_t>(plateau) && std::uniform_int_distribution<int>(0, 1)(rng))
        push(last_f + std::uniform_int_distribution<int>(0, 2)(rng) * 0.25,
             static_cast<float>(-std::uniform_int_distribution<int>(0, 4000)(rng) / 7.0));
    }
    EXPECT_TRUE(heap.empty());
  }
}

// The node store on a map whose block table is tiled and mapped lazily (over 256 KiB of entries) behaves as
// on a small map: every touched node is found again, Around gives the slots touch gives, and a short query
// needs the table's pages it touched, not the whole table.
TEST(NodeStore, TiledTableOfALargeMapMatchesTouchAndCountsPages) {
  GridGeometry g;
  g.size = Index3(1300, 700, 30);  // 163 x 88 x 4 blocks: a 224 KiB table, allocated whole
  g.resolution = 0.1;
  NodeStore small;
  small.reset(g);
  g.size = Index3(6400, 6400, 30);  // a 640 m forest: 800 x 800 x 4 blocks, a 9.8 MiB table
  NodeStore big;
  big.reset(g);
  std::mt19937 rng(3);
  std::vector<Index3> touched;
  for (int i = 0; i < 2000; ++i) {
    const Index3 p(std::uniform_int_distribution<int>(1, 6398)(rng),
                   std::uniform_int_distribution<int>(1, 6398)(rng),
                   std::uniform_int_distribution<int>(1, 28)(rng));
    const std::uint32_t slot = big.touch(p.x(), p.y(), p.z());
    EXPECT_EQ(big.find(p.x(), p.y(), p.z()), static_cast<std::int64_t>(slot));
    const NodeStore::Around around(big, p.x(), p.y(), p.z());
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::uint32_t s = around(dx, dy, dz);
          ASSERT_EQ(s, big.touch(p.x() + dx, p.y() + dy, p.z() + dz)) << p.transpose();
          const Node n = big.node(s);
          ASSERT_EQ(Index3(n.x, n.y, n.z), p + Index3(dx, dy, dz));
        }
    touched.push_back(p);
  }
  for (const Index3& p : touched) EXPECT_GE(big.find(p.x(), p.y(), p.z()), 0);
  EXPECT_EQ(big.find(5, 5, 5), -1);
  // After a reset the table is empty again, and a short query's table memory is a few 4 KiB pages.
  big.reset(g);
  EXPECT_EQ(big.find(touched[0].x(), touched[0].y(), touched[0].z()), -1);
  for (int x = 3000; x < 3100; ++x) big.touch(x, 3200, 10);  // 13 blocks in one row: one or two pages
  const std::int64_t blocks = 13 * static_cast<std::int64_t>(sizeof(NodeStore::Block)) + 13 * 4;
  EXPECT_LE(big.memory_bytes() - blocks, 2 * 4096);
  EXPECT_GT(big.memory_bytes() - blocks, 0);
  // A small map's table is allocated whole and counted whole.
  small.touch(3, 3, 3);
  EXPECT_EQ(small.memory_bytes(), static_cast<std::int64_t>(163 * 88 * 4 * 4 + sizeof(NodeStore::Block) + 4));
}

}  // namespace
}  // namespace sarbench::planners::detail
