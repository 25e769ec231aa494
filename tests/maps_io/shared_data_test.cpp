// Every world in ../shared/data/worlds loads, with voxel counts that agree with an independent count:
// OctoMap's own leaf iteration for .bt files, the number of listed voxels for .3dmap files.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "sarbench/maps_io/io.hpp"
#include "tests/test_support.hpp"

namespace sarbench::maps {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> files_with(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SharedWorlds, OctomapsAgreeWithOctomapLeafIteration) {
  SARBENCH_REQUIRE_DATA(data);
  const auto files = files_with(data + "/worlds/octomap", ".bt");
  ASSERT_GE(files.size(), 15U);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const LoadedWorld w = load_world(f);
    std::unique_ptr<octomap::OcTree> tree = std::make_unique<octomap::OcTree>(0.1);
    ASSERT_TRUE(tree->readBinary(f));
    std::int64_t occ = 0, fre = 0;
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      const std::int64_t side = std::int64_t{1} << (16 - it.getDepth());
      (tree->isNodeOccupied(*it) ? occ : fre) += side * side * side;
    }
    const VoxelCounts c = w.grid.counts();
    EXPECT_EQ(c.occupied, occ);
    EXPECT_EQ(c.free, fre);
    EXPECT_DOUBLE_EQ(w.grid.geometry().resolution, tree->getResolution());
    EXPECT_EQ(w.report.tree_nodes, static_cast<std::int64_t>(tree->size()));
  }
}

TEST(SharedWorlds, Forest6IsAllOccupiedAndWarns) {
  SARBENCH_REQUIRE_DATA(data);
  const LoadedWorld w = load_world(data + "/worlds/octomap/forest_gen/octomaps/forest6.bt");
  EXPECT_EQ(w.grid.counts().free, 0);
  EXPECT_FALSE(w.report.warnings.empty());
}

TEST(SharedWorlds, MovingAiMapsHaveTheListedVoxels) {
  SARBENCH_REQUIRE_DATA(data);
  const auto files = files_with(data + "/worlds/movingai3d", ".3dmap");
  ASSERT_EQ(files.size(), 30U);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    std::int64_t listed = 0;
    while (std::getline(in, line))
      if (!line.empty()) ++listed;
    const LoadedWorld w = load_world(f);
    EXPECT_EQ(w.grid.counts().occupied, listed);
    EXPECT_EQ(w.grid.counts().unknown, 0);
    EXPECT_DOUBLE_EQ(w.grid.geometry().resolution, 1.0);
    // The two bit planes of even BA3 (2.5e8 voxels) stay far under 100 MB: the known plane is elided.
    EXPECT_LT(w.grid.memory_bytes(), std::size_t{100} << 20);
  }
}

TEST(SharedWorlds, PointCloudsLoad) {
  SARBENCH_REQUIRE_DATA(data);
  const auto files = files_with(data + "/worlds/pcd", ".pcd");
  ASSERT_EQ(files.size(), 8U);
  for (const std::string& f : files) {
    SCOPED_TRACE(f);
    const LoadedWorld w = load_world(f);
    EXPECT_GT(w.report.points_read, 0);
    EXPECT_GT(w.grid.counts().occupied, 0);
    EXPECT_LE(w.grid.counts().occupied, w.report.points_read);
  }
}

}  // namespace
}  // namespace sarbench::maps
