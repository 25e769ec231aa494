#include "sarbench/maps/collision_map.hpp"

#include <cmath>
#include <vector>

namespace sarbench::maps {

const char* to_string(UnknownPolicy p) {
  return p == UnknownPolicy::kFree ? "free" : "occupied";
}
std::optional<UnknownPolicy> unknown_policy_from_string(const std::string& s) {
  if (s == "free") return UnknownPolicy::kFree;
  if (s == "occupied") return UnknownPolicy::kOccupied;
  return std::nullopt;
}
const char* to_string(InflationKernel k) {
  return k == InflationKernel::kCube ? "cube" : "sphere";
}
std::optional<InflationKernel> inflation_kernel_from_string(const std::string& s) {
  if (s == "cube") return InflationKernel::kCube;
  if (s == "sphere") return InflationKernel::kSphere;
  return std::nullopt;
}

int inflation_voxels_for(double radius_m, double resolution) {
  if (radius_m <= 0.0) return 0;
  return static_cast<int>(std::ceil(radius_m / resolution - 1e-9));
}

namespace {

// One pass of radius-1 dilation along x: row |= row << 1 | row >> 1 (bit order: x ascending).
void dilate_x1(BitGrid& b) {
  const Index3 s = b.size();
  const std::int64_t wpr = b.words_per_row();
  const int tail = s.x() & 63;
  const std::uint64_t last_mask = tail == 0 ? ~std::uint64_t{0} : ((std::uint64_t{1} << tail) - 1);
  std::vector<std::uint64_t> tmp(static_cast<std::size_t>(wpr));
  for (int z = 0; z < s.z(); ++z)
    for (int y = 0; y < s.y(); ++y) {
      std::uint64_t* r = b.row(y, z);
      for (std::int64_t w = 0; w < wpr; ++w) {
        const std::uint64_t up = (r[w] << 1) | (w > 0 ? r[w - 1] >> 63 : 0);
        const std::uint64_t down = (r[w] >> 1) | (w + 1 < wpr ? r[w + 1] << 63 : 0);
        tmp[w] = r[w] | up | down;
      }
      tmp[wpr - 1] &= last_mask;
      std::copy(tmp.begin(), tmp.end(), r);
    }
}

// One pass of radius-1 dilation along y (axis 1) or z (axis 2), on whole rows.
void dilate_yz1(BitGrid& b, int axis) {
  const BitGrid src = b;
  const Index3 s = b.size();
  const std::int64_t wpr = b.words_per_row();
  for (int z = 0; z < s.z(); ++z)
    for (int y = 0; y < s.y(); ++y) {
      std::uint64_t* r = b.row(y, z);
      for (int d = -1; d <= 1; d += 2) {
        const int yy = axis == 1 ? y + d : y, zz = axis == 2 ? z + d : z;
        if (yy < 0 || zz < 0 || yy >= s.y() || zz >= s.z()) continue;
        const std::uint64_t* o = src.row(yy, zz);
        for (std::int64_t w = 0; w < wpr; ++w) r[w] |= o[w];
      }
    }
}

}  // namespace

void dilate(BitGrid& bits, int k, InflationKernel kernel) {
  if (k <= 0) return;
  if (kernel == InflationKernel::kCube) {
    // A (2k+1)^3 cube is the composition of k unit cubes, and each unit cube is separable.
    for (int pass = 0; pass < k; ++pass) {
      dilate_x1(bits);
      dilate_yz1(bits, 1);
      dilate_yz1(bits, 2);
    }
    return;
  }
  std::vector<Index3> offsets;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx)
        if (dx * dx + dy * dy + dz * dz <= k * k) offsets.emplace_back(dx, dy, dz);
  const BitGrid src = bits;
  const Index3 s = bits.size();
  for (int z = 0; z < s.z(); ++z)
    for (int y = 0; y < s.y(); ++y) {
      const std::uint64_t* r = src.row(y, z);
      for (std::int64_t w = 0; w < src.words_per_row(); ++w) {
        std::uint64_t word = r[w];
        while (word) {
          const int x = static_cast<int>(w * 64 + std::countr_zero(word));
          word &= word - 1;
          for (const Index3& o : offsets) {
            const Index3 q(x + o.x(), y + o.y(), z + o.z());
            if (q.x() >= 0 && q.y() >= 0 && q.z() >= 0 && q.x() < s.x() && q.y() < s.y() && q.z() < s.z())
              bits.set(q, true);
          }
        }
      }
    }
}

CollisionMap::CollisionMap(const VoxelGrid& grid, const InflationOptions& inflation, UnknownPolicy unknown)
    : geometry_(grid.geometry()), bits_(grid.occupied_bits()), inflation_(inflation), unknown_(unknown) {
  if (unknown == UnknownPolicy::kOccupied && !grid.all_known()) {
    // blocked |= ~known (padding bits of ~known are cleared by and_not against a full plane below)
    BitGrid unknown_bits(geometry_.size, true);
    unknown_bits.and_not(grid.known_bits());
    bits_ |= unknown_bits;
  }
  inflation_voxels_ = inflation_voxels_for(inflation.radius_m, geometry_.resolution);
  dilate(bits_, inflation_voxels_, inflation.kernel);
}

}  // namespace sarbench::maps
