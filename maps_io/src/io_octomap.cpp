// OctoMap .bt / .ot reading with a strict parser of our own, and .bt writing straight from the bit planes.
//
// Why our own reader: OctoMap 1.9's readBinaryNode() does not check the stream after each read, so a
// truncated or corrupted .bt builds a tree from uninitialised bytes (in the worst case 8^16 nodes).
// This parser walks the same format with bounds checks, verifies the node count in the header, and
// rasterises leaves directly. The tests compare it with OctoMap's own leaf iteration.
//
// Formats (OctoMap 1.9, OcTreeBaseImpl / OccupancyOcTreeBase):
// - header lines: "# Octomap OcTree binary file" (.bt) or "# Octomap OcTree file" (.ot), comments,
//   "id <TreeType>", "size <nodes>", "res <metres>", "data".
// - .bt node: two bytes (children 0-3, 4-7), two bits per child: 00 none, 01 occupied leaf (bit 2i+1),
//   10 free leaf (bit 2i), 11 inner node; then the inner children, recursively, in child order.
// - .ot node: float log-odds, one byte of child-exists bits, then each existing child recursively.
//   A node without children is a leaf, occupied when log-odds >= 0 (OcTree's default threshold 0.5).
// - child index: bit 0 = x, bit 1 = y, bit 2 = z; 16 levels; key k covers [(k - 32768) r, (k - 32767) r).

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include "io_internal.hpp"
#include "sarbench/core/atomic_file.hpp"
#include "sarbench/core/error.hpp"
#include "sarbench/core/input_file.hpp"
#include "sarbench/maps_io/io.hpp"

namespace sarbench::maps {
namespace {

constexpr int kTreeDepth = 16;
constexpr const char* kBinaryMagic = "# Octomap OcTree binary file";
constexpr const char* kTextMagic = "# Octomap OcTree file";
constexpr int kKeyOffset = 32768;

struct Leaf {
  std::array<std::uint16_t, 3> key;  // min key corner
  std::uint8_t depth;
  bool occupied;
};

struct Header {
  std::string id;
  long long size = -1;
  double res = 0.0;
  std::size_t data_offset = 0;
};

std::string read_file(const std::string& path) {
  return read_input_file(path, "world file");
}

Header parse_header(const std::string& path, const std::string& bytes, bool binary) {
  const std::string magic = binary ? kBinaryMagic : kTextMagic;
  std::size_t pos = 0;
  long line_no = 0;
  Header h;
  auto next_line = [&](std::string& line) {
    if (pos >= bytes.size()) return false;
    const std::size_t nl = bytes.find('\n', pos);
    const std::size_t end = nl == std::string::npos ? bytes.size() : nl;
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos = nl == std::string::npos ? bytes.size() : nl + 1;
    ++line_no;
    return true;
  };
  std::string line;
  if (!next_line(line) || line.rfind(magic, 0) != 0) {
    const std::string other = binary ? kTextMagic : kBinaryMagic;
    if (line.rfind(other, 0) == 0)
      throw InputError(at_line(path, 1), std::string("this is an OctoMap ") + (binary ? ".ot" : ".bt") +
                                             " file; rename it to " + (binary ? ".ot" : ".bt"));
    throw InputError(at_line(path, 1), "expected the OctoMap header '" + magic + "'");
  }
  bool data = false;
  while (next_line(line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "data") {
      data = true;
      break;
    }
    if (key == "id") {
      ls >> h.id;
    } else if (key == "size") {
      if (!(ls >> h.size) || h.size < 0)
        throw InputError(at_line(path, line_no), "bad 'size' line: expected a node count");
    } else if (key == "res") {
      if (!(ls >> h.res) || !(h.res > 0.0) || !std::isfinite(h.res))
        throw InputError(at_line(path, line_no), "bad 'res' line: expected a positive resolution in metres");
    } else {
      throw InputError(at_line(path, line_no),
                       "unexpected header line '" + line + "' (expected id, size, res or data)");
    }
  }
  if (!data) throw InputError(path, "truncated header: no 'data' line");
  if (h.id.empty()) h.id = "OcTree";  // legacy .bt headers have no id line
  if (h.id != "OcTree")
    throw InputError(
        path, "tree type '" + h.id + "' is not supported: sarbench reads OcTree (occupancy) maps only");
  if (h.size < 0) throw InputError(path, "header has no 'size' line");
  if (h.res <= 0.0) throw InputError(path, "header has no 'res' line");
  h.data_offset = pos;
  return h;
}

class TreeParser {
 public:
  TreeParser(const std::string& path, const std::string& bytes, std::size_t offset)
      : path_(path), p_(bytes.data() + offset), end_(bytes.data() + bytes.size()) {}

  /// Walks a .bt subtree, calling on_leaf(const Leaf&) for every leaf in the file's order.
  template <class OnLeaf>
  void parse_bt(int depth, std::array<std::uint32_t, 3> lo, OnLeaf& on_leaf) {
    need(2, "node flags");
    const auto c1 = static_cast<std::uint8_t>(p_[0]), c2 = static_cast<std::uint8_t>(p_[1]);
    p_ += 2;
    std::array<std::uint8_t, 8> kind{};
    for (int i = 0; i < 8; ++i) {
      const std::uint8_t c = i < 4 ? c1 : c2;
      const int b = (i % 4) * 2;
      kind[i] =
          static_cast<std::uint8_t>(((c >> b) & 1U) | (((c >> (b + 1)) & 1U) << 1));  // bit0: free, bit1: occ
    }
    const std::uint32_t half = std::uint32_t{1} << (kTreeDepth - depth - 1);
    for (int i = 0; i < 8; ++i) {
      if (kind[i] == 0) continue;
      ++nodes_;
      const auto child = child_lo(lo, i, half);
      if (kind[i] == 3) {
        if (depth + 1 >= kTreeDepth) corrupt("an inner node below the finest level");
      } else {
        on_leaf(make_leaf(child, depth + 1, kind[i] == 2));
      }
    }
    for (int i = 0; i < 8; ++i)
      if (kind[i] == 3) parse_bt(depth + 1, child_lo(lo, i, half), on_leaf);
  }

  /// Walks a .ot subtree, calling on_leaf(const Leaf&) for every leaf.
  template <class OnLeaf>
  void parse_ot(int depth, std::array<std::uint32_t, 3> lo, OnLeaf& on_leaf) {
    need(5, "node data");
    float value;
    std::memcpy(&value, p_, sizeof(float));
    const auto children = static_cast<std::uint8_t>(p_[4]);
    p_ += 5;
    ++nodes_;
    if (!std::isfinite(value)) corrupt("a non-finite log-odds value");
    if (children == 0) {
      on_leaf(make_leaf(lo, depth, value >= 0.0f));
      return;
    }
    if (depth >= kTreeDepth) corrupt("children below the finest level");
    const std::uint32_t half = std::uint32_t{1} << (kTreeDepth - depth - 1);
    for (int i = 0; i < 8; ++i)
      if (children & (1U << i)) parse_ot(depth + 1, child_lo(lo, i, half), on_leaf);
  }

  long long nodes() const { return nodes_; }
  void add_root() { ++nodes_; }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  static std::array<std::uint32_t, 3> child_lo(std::array<std::uint32_t, 3> lo, int i, std::uint32_t half) {
    for (int k = 0; k < 3; ++k)
      if (i & (1 << k)) lo[k] += half;
    return lo;
  }
  static Leaf make_leaf(const std::array<std::uint32_t, 3>& lo, int depth, bool occ) {
    return Leaf{{static_cast<std::uint16_t>(lo[0]), static_cast<std::uint16_t>(lo[1]),
                 static_cast<std::uint16_t>(lo[2])},
                static_cast<std::uint8_t>(depth),
                occ};
  }
  void need(std::size_t n, const char* what) {
    if (static_cast<std::size_t>(end_ - p_) < n)
      throw InputError(path_, std::string("truncated tree data: the file ends inside ") + what + " after " +
                                  std::to_string(nodes_) + " nodes");
  }
  [[noreturn]] void corrupt(const std::string& what) {
    throw InputError(path_, "corrupted tree data: " + what + " after " + std::to_string(nodes_) + " nodes");
  }

  std::string path_;
  const char* p_;
  const char* end_;
  long long nodes_ = 0;
};

}  // namespace

namespace {

// One walk of the tree data, calling on_leaf for each leaf; the parser after it (node count, bytes left).
template <class OnLeaf>
TreeParser walk_tree(const std::string& path, const std::string& bytes, const Header& h, bool binary,
                     OnLeaf&& on_leaf) {
  TreeParser parser(path, bytes, h.data_offset);
  if (h.size > 0) {
    if (binary) {
      parser.add_root();
      parser.parse_bt(0, {0, 0, 0}, on_leaf);
    } else {
      parser.parse_ot(0, {0, 0, 0}, on_leaf);
    }
  }
  return parser;
}

// The leaves' key bounds, from a first walk that checks the data against the header.
struct LeafBounds {
  std::int64_t leaves = 0;
  std::array<std::int64_t, 3> kmin{INT64_MAX, INT64_MAX, INT64_MAX}, kmax{0, 0, 0};
};

LeafBounds leaf_bounds(const std::string& path, const std::string& bytes, const Header& h, bool binary,
                       LoadReport& report) {
  LeafBounds lb;
  const TreeParser parser = walk_tree(path, bytes, h, binary, [&](const Leaf& l) {
    ++lb.leaves;
    const std::int64_t span = std::int64_t{1} << (kTreeDepth - l.depth);
    for (int k = 0; k < 3; ++k) {
      lb.kmin[k] = std::min<std::int64_t>(lb.kmin[k], l.key[k]);
      lb.kmax[k] = std::max<std::int64_t>(lb.kmax[k], l.key[k] + span);
    }
  });
  if (parser.nodes() != h.size)
    throw InputError(path, "corrupted tree data: the header says " + std::to_string(h.size) +
                               " nodes, the data holds " + std::to_string(parser.nodes()));
  if (parser.remaining() > 0)
    report.warnings.push_back(std::to_string(parser.remaining()) + " bytes after the tree data were ignored");
  if (lb.leaves == 0) throw InputError(path, "the tree has no leaves: nothing to rasterise");
  report.tree_resolution_m = h.res;
  report.tree_nodes = parser.nodes();
  report.tree_leaves = lb.leaves;
  return lb;
}

// The grid: the leaves' bounds at the tree's resolution (native), else aligned at `res`.
GridGeometry tree_geometry(const std::string& path, const Header& h, const LeafBounds& lb, double res,
                           bool native) {
  GridGeometry g;
  if (native) {
    g.resolution = h.res;
    for (int k = 0; k < 3; ++k) {
      g.origin[k] = static_cast<double>(lb.kmin[k] - kKeyOffset) * h.res;
      g.size[k] = static_cast<int>(lb.kmax[k] - lb.kmin[k]);
    }
    return g;
  }
  Vec3 lo, hi;
  for (int k = 0; k < 3; ++k) {
    lo[k] = static_cast<double>(lb.kmin[k] - kKeyOffset) * h.res;
    hi[k] = static_cast<double>(lb.kmax[k] - kKeyOffset) * h.res;
  }
  return internal::aligned_geometry(path, lo, hi, res);
}

}  // namespace

// Two walks of the tree data, so that no list of its leaves is held (at 1 km, 8 bytes for each of some 1e8
// leaves): the first checks the data and finds the leaves' bounds, the second rasterises them.
VoxelGrid load_octomap(const std::string& path, const LoadOptions& options, LoadReport& report) {
  const bool binary = format_from_path(path) == WorldFormat::kOctomapBinary;
  const std::string bytes = read_file(path);
  const Header h = parse_header(path, bytes, binary);
  const LeafBounds lb = leaf_bounds(path, bytes, h, binary, report);
  const double res = options.resolution_m.value_or(h.res);
  if (!(res > 0.0)) throw UsageError("--resolution", "must be positive");
  const bool native = std::abs(res - h.res) <= 1e-12 * h.res;
  const GridGeometry g = tree_geometry(path, h, lb, res, native);
  check_memory_budget(path, g, options.memory_budget_bytes,
                      2 + options.extra_planes);  // known and occupied planes
  VoxelGrid grid(g, VoxelState::kUnknown);
  BitGrid& occ = grid.occupied_bits();
  walk_tree(path, bytes, h, binary, [&](const Leaf& l) {
    const std::int64_t span = std::int64_t{1} << (kTreeDepth - l.depth);
    std::array<int, 3> a{}, b{};
    for (int k = 0; k < 3; ++k) {
      if (native) {
        a[k] = static_cast<int>(l.key[k] - lb.kmin[k]);
        b[k] = static_cast<int>(l.key[k] + span - lb.kmin[k]);
      } else {
        const double lo = static_cast<double>(l.key[k] - kKeyOffset) * h.res;
        const double hi = static_cast<double>(l.key[k] + span - kKeyOffset) * h.res;
        a[k] = std::max(0, static_cast<int>(std::floor((lo - g.origin[k]) / res + 1e-9)));
        b[k] = std::min(g.size[k], static_cast<int>(std::ceil((hi - g.origin[k]) / res - 1e-9)));
      }
    }
    for (int z = a[2]; z < b[2]; ++z)
      for (int y = a[1]; y < b[1]; ++y) {
        grid.set_known_run(a[0], b[0], y, z);
        if (l.occupied) occ.set_run(a[0], b[0], y, z);
      }
  });
  if (grid.counts().unknown == 0) grid.mark_all_known();
  return grid;
}

namespace internal {

namespace {

// Writes an OcTree's binary stream bottom-up from the grid's bit planes, without building the tree: the same
// bytes as OctoMap's setNodeValue for every known voxel, toMaxLikelihood, prune and writeBinary, in memory
// proportional to the output. A node is absent when no voxel under it is known, a leaf when every voxel
// under it is known and in one state (what prune collapses), inner otherwise; the stream is the pre-order
// of the inner nodes, each as two bytes of 2-bit child codes (io.cpp's reader documents the format).
class BtWriter {
 public:
  // Child codes in the stream.
  enum Code : unsigned { kAbsent = 0, kFree = 1, kOccupied = 2, kInner = 3 };

  BtWriter(const VoxelGrid& grid, const Index3& key_lo)
      : occ_(grid.occupied_bits()), known_(grid.known_bits()), all_known_(grid.all_known()) {
    for (int k = 0; k < 3; ++k) {
      lo_[k] = key_lo[k];
      hi_[k] = key_lo[k] + grid.geometry().size[k];
    }
  }

  /// Writes the tree: the stream is in bytes(), its node count in nodes().
  void write_root() {
    const unsigned c = node(0, {0, 0, 0});
    if (c == kAbsent) return;
    ++nodes_;                                 // the root
    if (c != kInner) bytes_.assign(2, '\0');  // a root leaf: a node without children
  }
  const std::string& bytes() const { return bytes_; }
  long long nodes() const { return nodes_; }

 private:
  unsigned voxel(int kx, int ky, int kz) const {
    if (kx < lo_[0] || ky < lo_[1] || kz < lo_[2] || kx >= hi_[0] || ky >= hi_[1] || kz >= hi_[2])
      return kAbsent;
    const int x = kx - lo_[0], y = ky - lo_[1], z = kz - lo_[2];
    if (!all_known_ && !known_.get(x, y, z)) return kAbsent;
    return occ_.get(x, y, z) ? kOccupied : kFree;
  }

  // The node at `depth` (0: root, 16: a voxel) whose smallest key is `lo`.
  unsigned node(int depth, std::array<int, 3> lo) {
    if (depth == kTreeDepth) return voxel(lo[0], lo[1], lo[2]);
    const int side = 1 << (kTreeDepth - depth);
    for (int k = 0; k < 3; ++k)
      if (lo[k] >= hi_[k] || lo[k] + side <= lo_[k]) return kAbsent;
    const std::size_t at = bytes_.size();
    bytes_.append(2, '\0');  // this node's child codes, filled in below
    const int half = side / 2;
    std::array<unsigned, 8> code{};
    for (int i = 0; i < 8; ++i)
      code[i] = node(depth + 1,
                     {lo[0] + (i & 1 ? half : 0), lo[1] + (i & 2 ? half : 0), lo[2] + (i & 4 ? half : 0)});
    bool uniform = code[0] == kFree || code[0] == kOccupied;
    for (int i = 1; i < 8 && uniform; ++i) uniform = code[i] == code[0];
    const bool empty = std::all_of(code.begin(), code.end(), [](unsigned c) { return c == kAbsent; });
    if (uniform || empty) {
      bytes_.resize(at);  // no child wrote bytes: each is a leaf or absent
      return empty ? kAbsent : code[0];
    }
    std::uint8_t b[2] = {0, 0};
    for (int i = 0; i < 8; ++i) {
      b[i / 4] = static_cast<std::uint8_t>(b[i / 4] | (code[i] << ((i % 4) * 2)));
      if (code[i] != kAbsent) ++nodes_;
    }
    bytes_[at] = static_cast<char>(b[0]);
    bytes_[at + 1] = static_cast<char>(b[1]);
    return kInner;
  }

  const BitGrid& occ_;
  const BitGrid& known_;
  const bool all_known_;
  std::array<int, 3> lo_{}, hi_{};
  std::string bytes_;
  long long nodes_ = 0;
};

}  // namespace

void save_octomap_bt(const VoxelGrid& grid, const std::string& path) {
  const GridGeometry& g = grid.geometry();
  Index3 key_lo;
  for (int k = 0; k < 3; ++k) {
    const double q = g.origin[k] / g.resolution;
    if (std::abs(q - std::round(q)) > 1e-6)
      throw InputError(path,
                       "the grid origin is not a whole number of voxels from OctoMap's key origin; "
                       "a .bt of this grid would shift it");
    const double lo = std::round(q) + kKeyOffset;
    if (!(lo >= 0 && lo + g.size[k] <= 2.0 * kKeyOffset))
      throw InputError(path, std::string("the grid does not fit OctoMap's 16-bit keys along ") + "xyz"[k] +
                                 " (at most 65536 voxels around the origin)");
    key_lo[k] = static_cast<int>(lo);
  }
  BtWriter w(grid, key_lo);
  w.write_root();
  // OctoMap's header, resolution in the stream's default format (6 significant digits), as writeBinary.
  std::ostringstream head;
  head << kBinaryMagic
       << "\n# (feel free to add / change comments, but leave the first line as it is!)\n#\nid OcTree\nsize "
       << w.nodes() << "\nres " << g.resolution << "\ndata\n";
  write_file_atomic_via_path(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << head.str();
    out.write(w.bytes().data(), static_cast<std::streamsize>(w.bytes().size()));
    if (!out.flush()) throw InputError(path, "could not write the file");
  });
}

}  // namespace internal
}  // namespace sarbench::maps
