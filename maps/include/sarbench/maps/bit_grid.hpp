#pragma once
// A dense 3-D bit plane, one bit per voxel, rows padded to 64-bit words so that whole-row operations
// (dilation, counting) work on words. 2.5e8 voxels take about 31 MB.

#include <bit>
#include <cstdint>
#include <vector>

#include "sarbench/maps/geometry.hpp"

namespace sarbench::maps {

class BitGrid {
 public:
  BitGrid() = default;
  explicit BitGrid(const Index3& size, bool value = false);

  const Index3& size() const { return size_; }
  std::int64_t words_per_row() const { return words_per_row_; }

  bool get(int x, int y, int z) const {
    const std::uint64_t w = words_[word_index(x, y, z)];
    return (w >> (x & 63)) & 1U;
  }
  bool get(const Index3& i) const { return get(i.x(), i.y(), i.z()); }
  void set(int x, int y, int z, bool v) {
    std::uint64_t& w = words_[word_index(x, y, z)];
    const std::uint64_t m = std::uint64_t{1} << (x & 63);
    w = v ? (w | m) : (w & ~m);
  }
  void set(const Index3& i, bool v) { set(i.x(), i.y(), i.z(), v); }

  /// Sets bits [x0, x1) of row (y, z) to 1.
  void set_run(int x0, int x1, int y, int z);

  /// Three consecutive bits x-1, x, x+1 of row (y, z) as bits 0..2 (x-1 >= 0 and x+1 < size.x required).
  std::uint32_t get3(int x, int y, int z) const {
    const std::int64_t base = row_offset(y, z);
    const int b = x - 1;
    const std::int64_t wi = base + (b >> 6);
    const int sh = b & 63;
    std::uint64_t v = words_[wi] >> sh;
    if (sh > 61) v |= words_[wi + 1] << (64 - sh);
    return static_cast<std::uint32_t>(v & 7U);
  }

  /// The 3 x 3 x 3 bits around (x, y, z), bit (dx + 1) + 3 (dy + 1) + 9 (dz + 1) for dx, dy, dz in {-1, 0, 1}
  /// (the neighbourhood strictly inside the grid required): nine get3() sharing one word index and shift.
  std::uint32_t get3x3x3(int x, int y, int z) const {
    const int b = x - 1, sh = b & 63;
    const std::uint64_t* p = words_.data() + row_offset(y - 1, z - 1) + (b >> 6);
    const std::int64_t ry = words_per_row_, rz = words_per_row_ * size_.y();
    std::uint32_t m = 0;
    int bit = 0;
    for (int dz = 0; dz < 3; ++dz)
      for (int dy = 0; dy < 3; ++dy, bit += 3) {
        const std::uint64_t* w = p + dz * rz + dy * ry;
        std::uint64_t v = w[0] >> sh;
        if (sh > 61) v |= w[1] << (64 - sh);
        m |= static_cast<std::uint32_t>(v & 7U) << bit;
      }
    return m;
  }

  std::uint64_t* row(int y, int z) { return words_.data() + row_offset(y, z); }
  const std::uint64_t* row(int y, int z) const { return words_.data() + row_offset(y, z); }

  /// Number of set bits.
  std::int64_t count() const;
  std::size_t memory_bytes() const { return words_.capacity() * sizeof(std::uint64_t); }
  bool empty() const { return words_.empty(); }

  BitGrid& operator|=(const BitGrid& o);
  /// this &= ~o
  BitGrid& and_not(const BitGrid& o);
  bool operator==(const BitGrid& o) const { return size_ == o.size_ && words_ == o.words_; }

 private:
  std::int64_t row_offset(int y, int z) const { return (std::int64_t{z} * size_.y() + y) * words_per_row_; }
  std::int64_t word_index(int x, int y, int z) const { return row_offset(y, z) + (x >> 6); }
  void clear_padding();

  Index3 size_ = Index3::Zero();
  std::int64_t words_per_row_ = 0;
  std::vector<std::uint64_t> words_;
};

}  // namespace sarbench::maps
