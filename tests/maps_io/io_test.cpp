#include "sarbench/maps_io/io.hpp"

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "sarbench/core/error.hpp"
#include "sarbench/core/rng.hpp"
#include "sarbench/maps/generators.hpp"
#include "tests/test_support.hpp"

namespace sarbench::maps {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

VoxelGrid small_world() {
  ForestOptions o;
  o.size_x_m = 6;
  o.size_y_m = 4;
  o.size_z_m = 2;
  o.pillars = 8;
  o.hoops = 3;
  o.start_x_m = -2;
  o.goal_x_m = 2;
  o.clear_radius_m = 0.5;
  return generate_forest(o);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Expects InputError whose where() contains `where` and whose message contains `what`.
template <class F>
void expect_input_error(F&& f, const std::string& where, const std::string& what) {
  try {
    f();
    FAIL() << "no error; expected '" << what << "'";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find(where), std::string::npos) << e.where();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(WorldIo, RoundTripBt) {
  TempDir tmp;
  const VoxelGrid g = small_world();
  save_world(g, tmp.file("w.bt"));
  EXPECT_EQ(load_world(tmp.file("w.bt")).grid, g);
}

// OctoMap's own .bt of a grid (what sarbench's writer did until 2026-12-22): every known voxel set at the
// finest level, then toMaxLikelihood, prune and writeBinary. The oracle for the bottom-up writer.
std::string octomap_bt(const VoxelGrid& grid, const std::string& path) {
  const GridGeometry& g = grid.geometry();
  octomap::OcTree tree(g.resolution);
  const float occ = tree.getClampingThresMaxLog(), fre = tree.getClampingThresMinLog();
  const Index3 off = (g.origin / g.resolution).array().round().cast<int>();
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x) {
        const VoxelState s = grid.state(Index3(x, y, z));
        if (s == VoxelState::kUnknown) continue;
        const octomap::OcTreeKey key(static_cast<octomap::key_type>(x + off.x() + 32768),
                                     static_cast<octomap::key_type>(y + off.y() + 32768),
                                     static_cast<octomap::key_type>(z + off.z() + 32768));
        tree.setNodeValue(key, s == VoxelState::kOccupied ? occ : fre, true);
      }
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
  EXPECT_TRUE(tree.writeBinary(path));
  return read_bytes(path);
}

TEST(WorldIo, BtWriterEqualsOctomapByteForByte) {
  TempDir tmp;
  std::vector<std::pair<std::string, VoxelGrid>> grids;
  grids.emplace_back("forest", small_world());
  ForestOptions f;
  f.size_x_m = 12.8;  // 128 voxels: the grid fills whole octree nodes along x
  f.size_y_m = 5.2;
  f.size_z_m = 1.6;
  f.pillars = 20;
  f.hoops = 4;
  f.clear_radius_m = 0.1;
  grids.emplace_back("forest aligned", generate_forest(f));
  MazeOptions m;
  m.resolution_m = 0.25;
  grids.emplace_back("maze", generate_maze(m));
  // Random states, unknown included, at an origin off the key grid's centre.
  GridGeometry geo;
  geo.size = Index3(37, 21, 9);
  geo.origin = Vec3(-17, 23, -4) * 0.1;  // as the reader computes it from keys
  geo.resolution = 0.1;
  VoxelGrid r(geo, VoxelState::kUnknown);
  Rng rng(7);
  for (int i = 0; i < geo.num_voxels(); ++i) {
    const auto u = rng.below(8);
    if (u < 5) r.set_state(geo.unlinear(i), u < 1 ? VoxelState::kOccupied : VoxelState::kFree);
  }
  grids.emplace_back("random", r);
  // Large uniform blocks (what prune collapses), and a grid with nothing known.
  VoxelGrid blocks(geo, VoxelState::kFree);
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 16; ++y) blocks.occupied_bits().set_run(0, 32, y, z);
  grids.emplace_back("blocks", blocks);
  grids.emplace_back("occupied", VoxelGrid(geo, VoxelState::kOccupied));
  for (const auto& [name, g] : grids) {
    save_world(g, tmp.file("ours.bt"));
    const std::string ours = read_bytes(tmp.file("ours.bt"));
    EXPECT_EQ(ours, octomap_bt(g, tmp.file("theirs.bt"))) << name;
    EXPECT_EQ(load_world(tmp.file("ours.bt")).grid, g) << name;
  }
  // Nothing known: OctoMap writes an empty tree ("size 0" and no data), and so does sarbench.
  save_world(VoxelGrid(geo, VoxelState::kUnknown), tmp.file("empty.bt"));
  EXPECT_EQ(read_bytes(tmp.file("empty.bt")),
            octomap_bt(VoxelGrid(geo, VoxelState::kUnknown), tmp.file("e.bt")));
  // A grid beyond OctoMap's 16-bit keys cannot be written.
  GridGeometry wide;
  wide.size = Index3(70000, 1, 1);
  expect_input_error([&] { save_world(VoxelGrid(wide, VoxelState::kFree), tmp.file("wide.bt")); }, "wide.bt",
                     "16-bit keys");
}

TEST(WorldIo, RoundTripPcd) {
  TempDir tmp;
  const VoxelGrid g = small_world();
  save_world(g, tmp.file("w.pcd"));
  EXPECT_EQ(load_world(tmp.file("w.pcd")).grid, g);
}

TEST(WorldIo, RoundTrip3dmap) {
  TempDir tmp;
  GridGeometry geo;
  geo.resolution = 1.0;
  geo.size = Index3(9, 7, 5);
  VoxelGrid g(geo, VoxelState::kFree);
  g.set_state(Index3(0, 0, 0), VoxelState::kOccupied);
  g.set_state(Index3(8, 6, 4), VoxelState::kOccupied);
  g.set_state(Index3(3, 2, 1), VoxelState::kOccupied);
  save_world(g, tmp.file("w.3dmap"));
  EXPECT_EQ(load_world(tmp.file("w.3dmap")).grid, g);
  EXPECT_THROW(save_world(small_world(), tmp.file("x.3dmap")), InputError);
  EXPECT_FALSE(fs::exists(tmp.file("x.3dmap")));
}

TEST(WorldIo, OtWrittenByOctomapReadsLikeItsLeaves) {
  TempDir tmp;
  octomap::OcTree tree(0.1);
  for (int i = 0; i < 20; ++i) tree.updateNode(octomap::point3d(0.05f + 0.1f * i, 0.05f, 0.05f), true);
  for (int i = 0; i < 20; ++i) tree.updateNode(octomap::point3d(0.05f + 0.1f * i, 0.15f, 0.05f), false);
  ASSERT_TRUE(tree.write(tmp.file("t.ot")));
  const LoadedWorld w = load_world(tmp.file("t.ot"));
  EXPECT_EQ(w.grid.counts().occupied, 20);
  EXPECT_EQ(w.grid.counts().free, 20);
  EXPECT_EQ(w.report.tree_nodes, static_cast<std::int64_t>(tree.size()));
}

TEST(WorldIo, UnknownVoxelsStayUnknown) {
  TempDir tmp;
  GridGeometry geo;
  geo.resolution = 0.1;
  geo.size = Index3(8, 8, 8);
  VoxelGrid g(geo, VoxelState::kFree);
  g.set_state(Index3(3, 3, 3), VoxelState::kUnknown);
  g.set_state(Index3(4, 3, 3), VoxelState::kOccupied);
  save_world(g, tmp.file("u.bt"));
  const VoxelGrid r = load_world(tmp.file("u.bt")).grid;
  EXPECT_EQ(r, g);
  EXPECT_EQ(r.state(Index3(3, 3, 3)), VoxelState::kUnknown);
}

TEST(WorldIo, CoarserResolutionFromOctree) {
  TempDir tmp;
  const VoxelGrid g = small_world();
  save_world(g, tmp.file("w.bt"));
  LoadOptions o;
  o.resolution_m = 0.2;
  const VoxelGrid c = load_world(tmp.file("w.bt"), o).grid;
  EXPECT_DOUBLE_EQ(c.geometry().resolution, 0.2);
  EXPECT_EQ(c.geometry().size, Index3(30, 20, 10));
  // A coarse voxel is occupied iff one of its eight fine voxels is.
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 20; ++y)
      for (int x = 0; x < 30; ++x) {
        bool any = false;
        for (int k = 0; k < 8; ++k)
          any = any || g.occupied(Index3(2 * x + (k & 1), 2 * y + ((k >> 1) & 1), 2 * z + (k >> 2)));
        ASSERT_EQ(c.occupied(Index3(x, y, z)), any);
      }
}

TEST(WorldIoErrors, MissingFileAndUnknownExtension) {
  TempDir tmp;
  expect_input_error([&] { load_world(tmp.file("nope.bt")); }, "nope.bt", "no such file");
  write_text(tmp.file("w.xyz"), "1 2 3\n");
  expect_input_error([&] { load_world(tmp.file("w.xyz")); }, "w.xyz", "unknown world format");
}

TEST(WorldIoErrors, TruncatedAndCorruptedBt) {
  TempDir tmp;
  save_world(small_world(), tmp.file("w.bt"));
  const std::string bytes = read_bytes(tmp.file("w.bt"));
  const std::size_t data = bytes.find("data\n") + 5;
  for (const std::size_t cut : {data + 1, data + (bytes.size() - data) / 2, bytes.size() - 1}) {
    write_text(tmp.file("t.bt"), bytes.substr(0, cut));
    expect_input_error([&] { load_world(tmp.file("t.bt")); }, "t.bt", "truncated");
  }
  write_text(tmp.file("h.bt"), bytes.substr(0, data - 5));
  expect_input_error([&] { load_world(tmp.file("h.bt")); }, "h.bt", "truncated header");
  std::string corrupt = bytes;
  for (std::size_t i = data; i < corrupt.size(); i += 7) corrupt[i] = static_cast<char>(0xFF);
  write_text(tmp.file("c.bt"), corrupt);
  EXPECT_THROW(load_world(tmp.file("c.bt")), InputError);
  write_text(tmp.file("g.bt"), "garbage\n");
  expect_input_error([&] { load_world(tmp.file("g.bt")); }, "g.bt:1", "OctoMap header");
}

TEST(WorldIoErrors, TruncatedOtAndOtherTreeType) {
  TempDir tmp;
  octomap::OcTree tree(0.1);
  for (int i = 0; i < 50; ++i) tree.updateNode(octomap::point3d(0.1f * i, 0.3f, 0.2f), true);
  ASSERT_TRUE(tree.write(tmp.file("t.ot")));
  const std::string bytes = read_bytes(tmp.file("t.ot"));
  write_text(tmp.file("cut.ot"), bytes.substr(0, bytes.size() - 3));
  expect_input_error([&] { load_world(tmp.file("cut.ot")); }, "cut.ot", "truncated");
  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.1f, 0.1f, 0.1f), true);
  ASSERT_TRUE(color.write(tmp.file("color.ot")));
  expect_input_error([&] { load_world(tmp.file("color.ot")); }, "color.ot", "ColorOcTree");
}

const char* kPcdHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";

TEST(WorldIoErrors, PcdBrokenHeaderAndCountMismatch) {
  TempDir tmp;
  write_text(tmp.file("ok.pcd"), std::string(kPcdHeader) + "0 0 0\n1 1 1\nnan 0 0\n");
  const LoadedWorld w = load_world(tmp.file("ok.pcd"));
  EXPECT_EQ(w.report.points_read, 3);
  EXPECT_EQ(w.report.points_dropped_nonfinite, 1);
  EXPECT_EQ(w.grid.counts().occupied, 2);
  write_text(tmp.file("short.pcd"), std::string(kPcdHeader) + "0 0 0\n1 1 1\n");
  expect_input_error([&] { load_world(tmp.file("short.pcd")); }, "short.pcd", "POINTS says 3");
  write_text(tmp.file("nofields.pcd"), "VERSION 0.7\nSIZE 4 4 4\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0\n");
  expect_input_error([&] { load_world(tmp.file("nofields.pcd")); }, "nofields.pcd", "FIELDS");
  write_text(tmp.file("nodata.pcd"), "VERSION 0.7\nFIELDS x y z\n");
  expect_input_error([&] { load_world(tmp.file("nodata.pcd")); }, "nodata.pcd", "no DATA");
  write_text(tmp.file("wh.pcd"),
             "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 0\n");
  expect_input_error([&] { load_world(tmp.file("wh.pcd")); }, "wh.pcd", "WIDTH x HEIGHT");
  // Binary data shorter than announced.
  save_world(small_world(), tmp.file("b.pcd"));
  const std::string bin = read_bytes(tmp.file("b.pcd"));
  write_text(tmp.file("bcut.pcd"), bin.substr(0, bin.size() - 5));
  expect_input_error([&] { load_world(tmp.file("bcut.pcd")); }, "bcut.pcd", "binary data has");
}

TEST(WorldIoErrors, PcdFieldsMustBeReadable) {
  TempDir tmp;
  const auto pcd = [&](const std::string& name, const std::string& size, const std::string& type,
                       const std::string& count) {
    write_text(tmp.file(name), "FIELDS x y z\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count +
                                   "\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0\n");
    return tmp.file(name);
  };
  EXPECT_EQ(load_world(pcd("ok.pcd", "4 4 8", "F F F", "1 1 1")).report.points_read, 1);
  // COUNT 0 passed the old check and made Open3D read uninitialised memory.
  expect_input_error([&] { load_world(pcd("c0.pcd", "4 4 4", "F F F", "1 1 0")); }, "c0.pcd",
                     "COUNT of field 'z'");
  expect_input_error([&] { load_world(pcd("c2.pcd", "4 4 4", "F F F", "1 2 1")); }, "c2.pcd", "COUNT 1");
  expect_input_error([&] { load_world(pcd("s3.pcd", "4 3 4", "F F F", "1 1 1")); }, "s3.pcd",
                     "SIZE of field 'y'");
  expect_input_error([&] { load_world(pcd("f2.pcd", "4 2 4", "F F F", "1 1 1")); }, "f2.pcd", "float field");
  expect_input_error([&] { load_world(pcd("tq.pcd", "4 4 4", "F Q F", "1 1 1")); }, "tq.pcd",
                     "TYPE of field");
  expect_input_error([&] { load_world(pcd("t2.pcd", "4 4 4", "F F", "1 1 1")); }, "t2.pcd", "TYPE has 2");
  write_text(tmp.file("wh.pcd"),
             "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\nHEIGHT 4294967296\n"
             "DATA ascii\n");
  expect_input_error([&] { load_world(tmp.file("wh.pcd")); }, "wh.pcd", "WIDTH x HEIGHT is more than");
}

TEST(WorldIoErrors, CloudBeyondTheGridLimitIsRefused) {
  TempDir tmp;
  // One stray point at 1e30 m: the grid would need 1e31 voxels along x (once an overflow to an empty grid).
  write_text(tmp.file("far.pcd"), std::string(kPcdHeader) + "0 0 0\n1 1 1\n1e30 0 0\n");
  expect_input_error([&] { load_world(tmp.file("far.pcd")); }, "far.pcd", "more than 16777216 voxels");
  // A recorded grid (written by sarbench) of 2^31 - 1 voxels per axis.
  write_text(tmp.file("rec.pcd"), "# sarbench grid origin 0 0 0 resolution 0.1 size 2147483647 4 4\n" +
                                      std::string(kPcdHeader) + "0 0 0\n1 1 1\n1 0 0\n");
  expect_input_error([&] { load_world(tmp.file("rec.pcd")); }, "rec.pcd", "voxels along x");
  // 64 x 2^30 x 2^30 voxels once wrapped the memory estimate to 0, passing any budget.
  GridGeometry g;
  g.size = Index3(64, 1 << 30, 1 << 30);
  EXPECT_EQ(grid_memory_bytes(g), std::numeric_limits<std::size_t>::max());
  g.size = Index3(64, 1 << 20, 1 << 20);
  EXPECT_EQ(grid_memory_bytes(g), std::size_t{16} << 40);
  // A recorded point far outside its grid is counted as outside, not cast to an index.
  write_text(tmp.file("out.pcd"), "# sarbench grid origin 0 0 0 resolution 0.1 size 20 20 20\n" +
                                      std::string(kPcdHeader) + "0.05 0.05 0.05\n1 1 1\n1e30 0 0\n");
  const LoadedWorld w = load_world(tmp.file("out.pcd"));
  EXPECT_EQ(w.grid.counts().occupied, 2);
  ASSERT_EQ(w.report.warnings.size(), 1u);
  EXPECT_NE(w.report.warnings[0].find("1 points outside"), std::string::npos);
}

constexpr const char* kPlyHeader =
    "ply\nformat ascii 1.0\ncomment test\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string binary_ply(bool big_endian) {
  std::string s = std::string("ply\nformat ") + (big_endian ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  auto put = [&](const void* p, std::size_t n) {
    std::string b(static_cast<const char*>(p), n);
    if (big_endian) std::reverse(b.begin(), b.end());
    s += b;
  };
  for (float v : {0.05f, 0.05f, 0.05f, 1.05f, 0.55f, 0.25f}) put(&v, 4);
  s += '\x02';
  for (std::int32_t i : {0, 1}) put(&i, 4);
  return s;
}

TEST(WorldIo, PlyAsciiAndBinaryRead) {
  TempDir tmp;
  write_text(tmp.file("a.ply"), std::string(kPlyHeader) + "0 0 0\n1 1 1\n2 0.5 0\n3 0 1 2\n");
  const LoadedWorld a = load_world(tmp.file("a.ply"));
  EXPECT_EQ(a.report.points_read, 3);
  EXPECT_EQ(a.grid.counts().occupied, 3);
  std::vector<VoxelGrid> grids;
  for (bool big : {false, true}) {
    const std::string f = tmp.file(big ? "be.ply" : "le.ply");
    write_text(f, binary_ply(big));
    const LoadedWorld b = load_world(f);
    EXPECT_EQ(b.report.points_read, 2) << f;
    EXPECT_EQ(b.grid.counts().occupied, 2) << f;
    EXPECT_TRUE(b.grid.occupied_at(Vec3(0.05, 0.05, 0.05))) << f;
    EXPECT_TRUE(b.grid.occupied_at(Vec3(1.05, 0.55, 0.25))) << f;
    grids.push_back(b.grid);
  }
  EXPECT_EQ(grids[0], grids[1]);  // both byte orders give the same world
}

TEST(WorldIoErrors, PlyStructureIsCheckedBeforeOpen3D) {
  TempDir tmp;
  const auto expect = [&](const std::string& name, const std::string& text, const std::string& what) {
    write_text(tmp.file(name), text);
    expect_input_error([&] { load_world(tmp.file(name)); }, name, what);
  };
  const std::string vtx = "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n";
  expect("magic.ply", "plx\n", "first line must be 'ply'");
  expect("fmt.ply", "ply\nformat ascii 2.0\n" + vtx + "end_header\n", "version");
  expect("noend.ply", "ply\nformat ascii 1.0\n" + vtx, "no end_header");
  expect("type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n",
         "unknown PLY property type");
  expect("neg.ply", "ply\nformat ascii 1.0\nelement vertex -2\nend_header\n", "count of 0 or more");
  expect("twice.ply", "ply\nformat ascii 1.0\n" + vtx + vtx + "end_header\n", "declared twice");
  expect("noz.ply",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
         "no 'z' property");
  expect("list.ply",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\n"
         "property float z\nend_header\n1 0 0 0\n",
         "'x' is a list");
  expect("nlist.ply",
         "ply\nformat ascii 1.0\n" + vtx + "property list uchar float nx\nend_header\n0 0 0 1 0\n0 0 0 1 0\n",
         "'nx' is a list");
  expect("short.ply", "ply\nformat ascii 1.0\n" + vtx + "end_header\n0 0 0\n1 1\n", "ends inside row 1");
  expect("long.ply", "ply\nformat ascii 1.0\n" + vtx + "end_header\n0 0 0\n1 1 1\n2\n", "data continues");
  expect("nan.ply", "ply\nformat ascii 1.0\n" + vtx + "end_header\n0 0 0\n1 one 1\n", "not a number");
  // Found by scripts/fuzz: a list length beyond long long was cast before its range was tested.
  for (const char* n : {"8.88889e36", "-1", "1.5", "2e9"})
    expect("len.ply", std::string(kPlyHeader) + "0 0 0\n1 1 1\n2 0.5 0\n" + n + " 0 1 2\n",
           "'vertex_indices' in row 0 of element 'face' has a bad length");
  expect("empty.ply",
         "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n",
         "cloud is empty");
  const std::string le = binary_ply(false);
  expect("cut.ply", le.substr(0, le.size() - 3), "ends inside row 0 of element 'face'");
  expect("cutv.ply", le.substr(0, le.size() - 20), "ends inside row 1 of element 'vertex'");
  expect("extra.ply", le + "xyz", "3 bytes of data follow");
  std::string huge = le;
  huge[huge.size() - 9] = '\xff';  // the face's list length: 255 indices announced, 2 present
  expect("list_len.ply", huge, "ends inside row 0 of element 'face'");
}

TEST(WorldIoErrors, MovingAiMalformedAndOutOfBounds) {
  TempDir tmp;
  write_text(tmp.file("a.3dmap"), "voxel 4 4 4\n1 2 3\n1 2\n");
  expect_input_error([&] { load_world(tmp.file("a.3dmap")); }, "a.3dmap:3", "malformed");
  write_text(tmp.file("b.3dmap"), "voxel 4 4 4\n1 2 3\n4 0 0\n");
  expect_input_error([&] { load_world(tmp.file("b.3dmap")); }, "b.3dmap:3", "outside the map");
  write_text(tmp.file("c.3dmap"), "voxels 4 4\n");
  expect_input_error([&] { load_world(tmp.file("c.3dmap")); }, "c.3dmap:1", "voxel W H D");
  write_text(tmp.file("d.3dmap"), "voxel 4 4 4\n1 x 3\n");
  expect_input_error([&] { load_world(tmp.file("d.3dmap")); }, "d.3dmap:2", "malformed");
}

TEST(WorldIoErrors, MemoryBudgetSuggestsCoarserResolution) {
  TempDir tmp;
  write_text(tmp.file("big.3dmap"), "voxel 1000 1000 1000\n");
  LoadOptions o;
  o.memory_budget_bytes = 64 << 20;
  expect_input_error([&] { load_world(tmp.file("big.3dmap"), o); }, "big.3dmap", "coarser --resolution");
  save_world(small_world(), tmp.file("w.bt"));
  o.resolution_m = 0.001;
  expect_input_error([&] { load_world(tmp.file("w.bt"), o); }, "w.bt", "memory budget");
}

TEST(WorldIoErrors, MemoryBudgetCountsEveryPlaneOfTheLoad) {
  // 640 x 640 x 10 voxels: one bit plane is 10 words x 640 x 10 rows = 512000 bytes.
  const std::string spec = "forest:seed=1,size_x=64,size_y=64,size_z=1,pillars=20,hoops=0";
  LoadOptions o;
  o.memory_budget_bytes = 1000000;  // two planes, not three
  EXPECT_EQ(load_world(spec, o).grid.geometry().size, Index3(640, 640, 10));
  o.extra_planes = 2;  // a collision map and its inflation's scratch plane
  expect_input_error([&] { load_world(spec, o); }, spec, "needs 1 MiB at the peak of its load (3 bit planes");
  // Generated worlds obey the budget too; perlin's noise values count (65 planes).
  o.extra_planes = 0;
  o.memory_budget_bytes = 20 * 512000;
  expect_input_error([&] { load_world("perlin:size_x=64,size_y=64,size_z=1", o); }, "perlin",
                     "65 bit planes");
  EXPECT_NO_THROW(load_world("perlin:size_x=64,size_y=64,size_z=1,fill=0", o));
  // A MovingAI map's grid is all known (one plane); an octree's has unknown voxels (two).
  TempDir tmp;
  write_text(tmp.file("m.3dmap"), "voxel 640 640 10\n");
  o.memory_budget_bytes = 512000;
  EXPECT_NO_THROW(load_world(tmp.file("m.3dmap"), o));
  o.extra_planes = 1;
  expect_input_error([&] { load_world(tmp.file("m.3dmap"), o); }, "m.3dmap", "2 bit planes");
}

TEST(WorldIo, ResolutionReachesGenerators) {
  LoadOptions o;
  o.resolution_m = 0.2;
  const LoadedWorld w = load_world("forest:seed=1,size_x=10,size_y=10", o);
  EXPECT_EQ(w.grid.geometry().resolution, 0.2);
  EXPECT_EQ(w.grid.geometry().size, Index3(50, 50, 15));
  const auto& p = w.report.parameters;
  EXPECT_NE(std::find(p.begin(), p.end(), std::pair<std::string, std::string>("resolution", "0.2")), p.end());
  // The same resolution twice is fine; two different ones are a usage error.
  EXPECT_NO_THROW(load_world("forest:seed=1,size_x=10,size_y=10,resolution=0.2", o));
  EXPECT_THROW(load_world("forest:seed=1,size_x=10,size_y=10,resolution=0.1", o), UsageError);
}

TEST(WorldIoErrors, AllOccupiedWorldLoadsWithAWarning) {
  TempDir tmp;
  GridGeometry geo;
  geo.size = Index3(4, 4, 4);
  save_world(VoxelGrid(geo, VoxelState::kOccupied), tmp.file("full.bt"));
  const LoadedWorld w = load_world(tmp.file("full.bt"));
  EXPECT_EQ(w.grid.counts().free, 0);
  ASSERT_EQ(w.report.warnings.size(), 1U);
  EXPECT_NE(w.report.warnings[0].find("every known voxel is occupied"), std::string::npos);
}

TEST(WorldIo, MostlyUnknownWorldWarnsAboutThePolicy) {
  TempDir tmp;
  GridGeometry geo;
  geo.resolution = 0.1;
  geo.size = Index3(8, 8, 8);
  VoxelGrid g(geo, VoxelState::kUnknown);
  g.set_state(Index3(0, 0, 0), VoxelState::kFree);  // two known corners keep the tree's bounds
  g.set_state(Index3(7, 7, 7), VoxelState::kOccupied);
  save_world(g, tmp.file("scan.bt"));
  const LoadedWorld w = load_world(tmp.file("scan.bt"));
  ASSERT_EQ(w.grid.counts().unknown, 510);
  EXPECT_TRUE(w.report.warnings.empty());
  const auto warnings = planning_warnings(w, UnknownPolicy::kFree);
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_NE(warnings[0].find("most voxels (100 %) are unknown"), std::string::npos);
  EXPECT_NE(warnings[0].find("--unknown occupied"), std::string::npos);
  EXPECT_TRUE(planning_warnings(w, UnknownPolicy::kOccupied).empty());  // the user chose the safe reading
  // One unknown voxel in 512 is no reason to warn.
  VoxelGrid few(geo, VoxelState::kFree);
  few.set_state(Index3(3, 3, 3), VoxelState::kUnknown);
  save_world(few, tmp.file("few.bt"));
  EXPECT_TRUE(planning_warnings(load_world(tmp.file("few.bt")), UnknownPolicy::kFree).empty());
}

TEST(WorldIoErrors, FailedWriteLeavesNoFile) {
  TempDir tmp;
  EXPECT_THROW(save_world(small_world(), tmp.file("w.ply")), InputError);
  std::ofstream(tmp.file("plain")) << "x";  // a file where a folder would have to be
  EXPECT_THROW(save_world(small_world(), tmp.file("plain/w.bt")), InputError);
  for (const auto& e : fs::directory_iterator(tmp.path()))
    if (e.path().filename() != "plain") ADD_FAILURE() << "left behind: " << e.path();
  // A missing folder is created for the output.
  save_world(small_world(), tmp.file("new/w.bt"));
  EXPECT_TRUE(fs::exists(tmp.file("new/w.bt")));
}

}  // namespace
}  // namespace sarbench::maps
