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

}  // namespace
}  // namespace sarbench::planners::detail
