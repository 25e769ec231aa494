#include "sarbench/eval/queries.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "sarbench/core/error.hpp"
#include "tests/test_support.hpp"

namespace sarbench::eval {
namespace {

TEST(Queries, MovingAiScenarioInVoxelCentres) {
  test::TempDir tmp;
  std::ofstream(tmp.file("m.3dscen")) << "version 1\nm.3dmap\n1 2 3 4 5 6 7.5 1.01\n";
  maps::GridGeometry g;
  g.resolution = 1.0;
  g.size = maps::Index3(10, 10, 10);
  const auto q = load_queries(tmp.file("m.3dscen"), g, -1);
  ASSERT_EQ(q.size(), 1U);
  EXPECT_EQ(q[0].start, maps::Vec3(1.5, 2.5, 3.5));
  EXPECT_EQ(q[0].goal, maps::Vec3(4.5, 5.5, 6.5));
  EXPECT_DOUBLE_EQ(*q[0].reference_cost, 7.5);
  EXPECT_DOUBLE_EQ(q[0].reference_rounding, 0.05);
  std::ofstream(tmp.file("bad.3dscen")) << "version 1\nm\n1 2 3 4 5\n";
  try {
    load_queries(tmp.file("bad.3dscen"), g, -1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("bad.3dscen:3"), std::string::npos);
  }
}

TEST(Queries, ForestGenCsvHonoursMapId) {
  test::TempDir tmp;
  std::ofstream(tmp.file("q.csv")) << "#trial,map_id,start_x,start_y,start_z,end_x,end_y,end_z\n"
                                      "0,0,1,2,1,3,4,1\n1,1,-1,-2,1,-3,-4,1\n2,0,0,0,1,1,1,1\n";
  EXPECT_EQ(load_csv(tmp.file("q.csv"), -1).size(), 3U);
  const auto q = load_csv(tmp.file("q.csv"), 1);
  ASSERT_EQ(q.size(), 1U);
  EXPECT_EQ(q[0].start, maps::Vec3(-1, -2, 1));
  std::ofstream(tmp.file("plain.csv")) << "1,2,3,4,5,6\n1,2,3\n";
  EXPECT_THROW(load_csv(tmp.file("plain.csv"), -1), InputError);
  EXPECT_THROW(load_queries(tmp.file("none.csv"), maps::GridGeometry{}, -1), InputError);
}

TEST(Queries, CsvCellsMustBeFiniteNumbersAndMapIdsWhole) {
  test::TempDir tmp;
  const auto error_of = [&](const std::string& text) -> std::string {
    std::ofstream(tmp.file("q.csv")) << text;
    try {
      load_csv(tmp.file("q.csv"), 1);
    } catch (const InputError& e) {
      return e.where() + ": " + e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error_of("1, 2 ,3,4,5,6\n"), "no error");  // spaces around numbers are fine
  EXPECT_NE(error_of("0,nan,1,1,0,1\n").find("q.csv:1: expected finite numbers"), std::string::npos);
  EXPECT_NE(error_of("0,0,1,1,0,inf\n").find("got 'inf'"), std::string::npos);
  EXPECT_NE(error_of("0,0,1,1,0,1.5abc\n").find("got '1.5abc'"), std::string::npos);  // stod took 1.5
  // A map id of 1e30 was cast to int (undefined behaviour) before it was compared.
  EXPECT_NE(error_of("trial,map_id,sx,sy,sz,gx,gy,gz\n0,1e30,0,0,1,1,0,1\n").find("q.csv:2: map_id"),
            std::string::npos);
  EXPECT_NE(error_of("trial,map_id,sx,sy,sz,gx,gy,gz\n0,1.5,0,0,1,1,0,1\n").find("whole number"),
            std::string::npos);
}

TEST(Queries, RandomQueriesAreFreeFarAndDeterministic) {
  maps::GridGeometry g;
  g.size = maps::Index3(30, 30, 5);
  g.resolution = 0.2;
  maps::VoxelGrid grid(g, maps::VoxelState::kFree);
  for (int y = 0; y < 30; ++y) grid.set_state(maps::Index3(15, y, 2), maps::VoxelState::kOccupied);
  const maps::CollisionMap map(grid, {}, maps::UnknownPolicy::kFree);
  const auto a = random_queries(map, 50, 9, 2.0), b = random_queries(map, 50, 9, 2.0);
  ASSERT_EQ(a.size(), 50U);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_FALSE(map.blocked_at(a[i].start));
    EXPECT_FALSE(map.blocked_at(a[i].goal));
    EXPECT_GE((a[i].start - a[i].goal).norm(), 2.0);
  }
}

}  // namespace
}  // namespace sarbench::eval
