// Point clouds (.pcd, .ply) read through Open3D and voxelised; .pcd written directly.
// Open3D reads PCD and PLY data but does not check a header against its data, so both are validated here
// first. PCD: fields x, y, z present; SIZE, TYPE and COUNT consistent; POINTS = WIDTH * HEIGHT; the data
// section holds exactly POINTS points. PLY: see ply_check.cpp.

#include <open3d/geometry/PointCloud.h>
#include <open3d/io/PointCloudIO.h>
#include <open3d/utility/Logging.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "io_internal.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/maps_io/io.hpp"

namespace sarbench::maps {
namespace {

struct PcdHeader {
  std::vector<std::string> fields, types;
  std::vector<int> sizes, counts;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::size_t data_offset = 0;
  std::optional<GridGeometry> sarbench_grid;  // from a "# sarbench grid ..." comment
};

// sarbench's "# sarbench grid origin X Y Z resolution R size NX NY NZ" comment (after the '#').
void read_grid_comment(std::istringstream& ls, PcdHeader& h) {
  std::string hash, tag, what;
  ls >> hash >> tag >> what;
  if (tag == "sarbench" && what == "grid") {
    GridGeometry g;
    std::string k1, k2, k3;
    if (ls >> k1 >> g.origin.x() >> g.origin.y() >> g.origin.z() >> k2 >> g.resolution >> k3 >> g.size.x() >>
            g.size.y() >> g.size.z() &&
        k1 == "origin" && k2 == "resolution" && k3 == "size" && g.resolution > 0 && g.size.minCoeff() > 0)
      h.sarbench_grid = g;
  }
}

// The header's lines up to DATA, each key read into h.
void read_pcd_header_lines(const std::string& path, std::ifstream& in, PcdHeader& h) {
  std::string line;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream ls(line);
    if (line[0] == '#') {
      read_grid_comment(ls, h);
      continue;
    }
    std::string key;
    ls >> key;
    auto ints = [&](std::vector<int>& out) {
      int v;
      while (ls >> v) out.push_back(v);
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      std::string f;
      while (ls >> f) h.fields.push_back(f);
    } else if (key == "SIZE") {
      ints(h.sizes);
    } else if (key == "TYPE") {
      std::string t;
      while (ls >> t) h.types.push_back(t);
    } else if (key == "COUNT") {
      ints(h.counts);
    } else if (key == "WIDTH") {
      if (!(ls >> h.width) || h.width < 0)
        throw InputError(at_line(path, line_no), "bad WIDTH: expected a count");
    } else if (key == "HEIGHT") {
      if (!(ls >> h.height) || h.height < 0)
        throw InputError(at_line(path, line_no), "bad HEIGHT: expected a count");
    } else if (key == "POINTS") {
      if (!(ls >> h.points) || h.points < 0)
        throw InputError(at_line(path, line_no), "bad POINTS: expected a count");
    } else if (key == "DATA") {
      ls >> h.data;
      h.data_offset = static_cast<std::size_t>(in.tellg());
      break;
    } else {
      throw InputError(at_line(path, line_no), "unexpected PCD header line '" + line.substr(0, 40) + "'");
    }
  }
}

// FIELDS, SIZE, TYPE and COUNT agree and describe numbers; x, y and z are single values.
void check_pcd_fields(const std::string& path, PcdHeader& h) {
  auto has = [&](const char* f) { return std::find(h.fields.begin(), h.fields.end(), f) != h.fields.end(); };
  if (!has("x") || !has("y") || !has("z"))
    throw InputError(path, "broken PCD header: FIELDS must include x, y and z");
  if (h.sizes.size() != h.fields.size())
    throw InputError(path, "broken PCD header: SIZE has " + std::to_string(h.sizes.size()) + " entries for " +
                               std::to_string(h.fields.size()) + " FIELDS");
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.counts.size() != h.fields.size())
    throw InputError(path, "broken PCD header: COUNT does not match FIELDS");
  if (h.types.size() != h.fields.size())
    throw InputError(path, "broken PCD header: TYPE has " + std::to_string(h.types.size()) + " entries for " +
                               std::to_string(h.fields.size()) + " FIELDS");
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const std::string& f = h.fields[i];
    const int size = h.sizes[i];
    const std::string& type = h.types[i];
    if (size != 1 && size != 2 && size != 4 && size != 8)
      throw InputError(path, "broken PCD header: SIZE of field '" + f + "' is " + std::to_string(size) +
                                 ", expected 1, 2, 4 or 8");
    if (type != "I" && type != "U" && type != "F")
      throw InputError(path,
                       "broken PCD header: TYPE of field '" + f + "' is '" + type + "', expected I, U or F");
    if (type == "F" && size != 4 && size != 8)
      throw InputError(path, "broken PCD header: float field '" + f + "' has SIZE " + std::to_string(size) +
                                 ", expected 4 or 8");
    if (h.counts[i] < 1 || h.counts[i] > 1 << 20)
      throw InputError(path, "broken PCD header: COUNT of field '" + f + "' is " +
                                 std::to_string(h.counts[i]) + ", expected 1 or more");
    if ((f == "x" || f == "y" || f == "z") && h.counts[i] != 1)
      throw InputError(path, "broken PCD header: field '" + f + "' must have COUNT 1");
  }
}

// WIDTH, HEIGHT and POINTS agree and stay within 2^31 points.
void check_pcd_counts(const std::string& path, PcdHeader& h) {
  if (h.width < 0) throw InputError(path, "broken PCD header: no WIDTH");
  constexpr long long kMaxPoints = 1LL << 31;
  if (h.width > kMaxPoints || h.height > kMaxPoints || h.width * h.height > kMaxPoints)
    throw InputError(
        path, "broken PCD header: WIDTH x HEIGHT is more than " + std::to_string(kMaxPoints) + " points");
  if (h.points < 0) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw InputError(path, "broken PCD header: POINTS " + std::to_string(h.points) +
                               " differs from WIDTH x HEIGHT = " + std::to_string(h.width * h.height));
}

PcdHeader parse_pcd_header(const std::string& path, std::ifstream& in) {
  PcdHeader h;
  read_pcd_header_lines(path, in, h);
  if (h.data.empty()) throw InputError(path, "broken PCD header: no DATA line");
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw InputError(
        path, "broken PCD header: DATA must be ascii, binary or binary_compressed, not '" + h.data + "'");
  check_pcd_fields(path, h);
  check_pcd_counts(path, h);
  return h;
}

void check_pcd_data(const std::string& path, std::ifstream& in, const PcdHeader& h) {
  long long point_bytes = 0;
  for (std::size_t i = 0; i < h.sizes.size(); ++i)
    point_bytes += static_cast<long long>(h.sizes[i]) * h.counts[i];
  if (h.points > 0 && point_bytes > (1LL << 50) / h.points)
    throw InputError(path, "broken PCD header: " + std::to_string(h.points) + " points of " +
                               std::to_string(point_bytes) + " bytes are more data than any file holds");
  in.seekg(0, std::ios::end);
  const long long file_size = in.tellg();
  const long long rest = file_size - static_cast<long long>(h.data_offset);
  if (h.data == "ascii") {
    in.seekg(static_cast<std::streamoff>(h.data_offset));
    long long lines = 0;
    std::string line;
    while (std::getline(in, line)) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) ++lines;
    }
    if (lines != h.points)
      throw InputError(path, "POINTS says " + std::to_string(h.points) + " but the ascii data has " +
                                 std::to_string(lines) + " points");
  } else if (h.data == "binary") {
    if (rest != h.points * point_bytes)
      throw InputError(path, "POINTS says " + std::to_string(h.points) + " (" +
                                 std::to_string(h.points * point_bytes) + " bytes) but the binary data has " +
                                 std::to_string(rest) + " bytes");
  } else {
    std::uint32_t sizes[2] = {0, 0};
    in.seekg(static_cast<std::streamoff>(h.data_offset));
    if (rest < 8 || !in.read(reinterpret_cast<char*>(sizes), 8))
      throw InputError(path, "truncated binary_compressed data: no size words");
    if (static_cast<long long>(sizes[1]) != h.points * point_bytes)
      throw InputError(path, "POINTS says " + std::to_string(h.points) +
                                 " but the compressed data decompresses to " + std::to_string(sizes[1]) +
                                 " bytes, not " + std::to_string(h.points * point_bytes));
    if (static_cast<long long>(sizes[0]) > rest - 8)
      throw InputError(path, "truncated binary_compressed data: " + std::to_string(sizes[0]) +
                                 " bytes announced, " + std::to_string(rest - 8) + " present");
  }
}

}  // namespace

VoxelGrid load_point_cloud(const std::string& path, const LoadOptions& options, LoadReport& report) {
  std::optional<GridGeometry> recorded;
  long long expected_points = -1;
  const auto format = format_from_path(path);
  if (format == WorldFormat::kPly) internal::check_ply(path);
  if (format == WorldFormat::kPcd) {
    std::ifstream in = open_input_file(path, "world file");
    const PcdHeader h = parse_pcd_header(path, in);
    in.clear();
    check_pcd_data(path, in, h);
    recorded = h.sarbench_grid;
    expected_points = h.points;
  }
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
  open3d::geometry::PointCloud cloud;
  open3d::io::ReadPointCloudOption opt;
  opt.remove_nan_points = false;
  opt.remove_infinite_points = false;
  if (!open3d::io::ReadPointCloud(path, cloud, opt))
    throw InputError(path, "Open3D could not read this point cloud");
  report.points_read = static_cast<std::int64_t>(cloud.points_.size());
  if (expected_points >= 0 && report.points_read != expected_points)
    throw InputError(path, "POINTS says " + std::to_string(expected_points) + " but " +
                               std::to_string(report.points_read) + " points were read");
  std::vector<Vec3> pts;
  pts.reserve(cloud.points_.size());
  for (const auto& p : cloud.points_) {
    if (p.allFinite())
      pts.push_back(p);
    else
      ++report.points_dropped_nonfinite;
  }
  if (report.points_dropped_nonfinite > 0)
    report.warnings.push_back(std::to_string(report.points_dropped_nonfinite) +
                              " NaN or infinite points dropped");
  if (pts.empty() && !recorded)
    throw InputError(path, "the cloud has no finite points: its bounds are undefined");

  GridGeometry g;
  if (recorded && (!options.resolution_m || std::abs(*options.resolution_m - recorded->resolution) < 1e-12)) {
    g = *recorded;  // written by sarbench: read back the same grid
  } else {
    const double res = options.resolution_m.value_or(0.1);
    if (!(res > 0.0)) throw UsageError("--resolution", "must be positive");
    Vec3 lo = pts.front(), hi = pts.front();
    for (const Vec3& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vec3 m = Vec3::Constant(options.pcd_margin_m);
    g = internal::aligned_geometry(path, lo - m, hi + m + Vec3::Constant(res * 1e-6), res);
  }
  check_memory_budget(path, g, options.memory_budget_bytes,
                      1 + options.extra_planes);  // every voxel known: one plane
  VoxelGrid grid(g, VoxelState::kFree);
  std::int64_t outside = 0;
  for (const Vec3& p : pts) {
    // A small epsilon puts points that sit exactly on a voxel boundary (clouds sampled on the grid) into
    // the upper voxel consistently despite float rounding.
    const Vec3 q = ((p - g.origin) / g.resolution + Vec3::Constant(1e-6)).array().floor();
    // Compared as doubles first: a point far outside a recorded grid has no int index.
    if ((q.array() >= 0.0).all() && (q.array() < g.size.cast<double>().array()).all())
      grid.set_state(q.cast<int>(), VoxelState::kOccupied);
    else
      ++outside;
  }
  if (outside > 0)
    report.warnings.push_back(std::to_string(outside) + " points outside the recorded grid were ignored");
  return grid;
}

namespace internal {

void save_pcd(const VoxelGrid& grid, const std::string& path) {
  const GridGeometry& g = grid.geometry();
  std::vector<float> xyz;
  for (int z = 0; z < g.size.z(); ++z)
    for (int y = 0; y < g.size.y(); ++y)
      for (int x = 0; x < g.size.x(); ++x)
        if (grid.occupied(Index3(x, y, z))) {
          const Vec3 c = g.center(Index3(x, y, z));
          xyz.push_back(static_cast<float>(c.x()));
          xyz.push_back(static_cast<float>(c.y()));
          xyz.push_back(static_cast<float>(c.z()));
        }
  const std::size_t n = xyz.size() / 3;
  write_file_atomic(path, [&](std::ostream& os) {
    os.precision(17);
    os << "# .PCD v0.7 - Point Cloud Data file format (occupied voxel centres, written by sarbench)\n"
       << "# sarbench grid origin " << g.origin.x() << ' ' << g.origin.y() << ' ' << g.origin.z()
       << " resolution " << g.resolution << " size " << g.size.x() << ' ' << g.size.y() << ' ' << g.size.z()
       << "\n"
       << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n << "\nHEIGHT 1\n"
       << "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA binary\n";
    os.write(reinterpret_cast<const char*>(xyz.data()),
             static_cast<std::streamsize>(xyz.size() * sizeof(float)));
  });
}

}  // namespace internal
}  // namespace sarbench::maps
