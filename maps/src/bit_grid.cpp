#include "sarbench/maps/bit_grid.hpp"

#include <cassert>

namespace sarbench::maps {

BitGrid::BitGrid(const Index3& size, bool value) : size_(size) {
  assert(size.minCoeff() >= 0);
  words_per_row_ = (size.x() + 63) / 64;
  words_.assign(static_cast<std::size_t>(words_per_row_) * size.y() * size.z(),
                value ? ~std::uint64_t{0} : 0);
  if (value) clear_padding();
}

void BitGrid::clear_padding() {
  const int tail = size_.x() & 63;
  if (tail == 0 || words_per_row_ == 0) return;
  const std::uint64_t mask = (std::uint64_t{1} << tail) - 1;
  for (std::int64_t r = 0; r < std::int64_t{size_.y()} * size_.z(); ++r)
    words_[r * words_per_row_ + words_per_row_ - 1] &= mask;
}

void BitGrid::set_run(int x0, int x1, int y, int z) {
  if (x0 >= x1) return;
  std::uint64_t* r = row(y, z);
  int w0 = x0 >> 6, w1 = (x1 - 1) >> 6;
  const std::uint64_t first = ~std::uint64_t{0} << (x0 & 63);
  const int last_bits = ((x1 - 1) & 63) + 1;
  const std::uint64_t last = last_bits == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << last_bits) - 1);
  if (w0 == w1) {
    r[w0] |= first & last;
    return;
  }
  r[w0] |= first;
  for (int w = w0 + 1; w < w1; ++w) r[w] = ~std::uint64_t{0};
  r[w1] |= last;
}

std::int64_t BitGrid::count() const {
  std::int64_t n = 0;
  for (const std::uint64_t w : words_) n += std::popcount(w);
  return n;
}

BitGrid& BitGrid::operator|=(const BitGrid& o) {
  assert(o.size_ == size_);
  for (std::size_t i = 0; i < words_.size(); ++i) words_[i] |= o.words_[i];
  return *this;
}

BitGrid& BitGrid::and_not(const BitGrid& o) {
  assert(o.size_ == size_);
  for (std::size_t i = 0; i < words_.size(); ++i) words_[i] &= ~o.words_[i];
  return *this;
}

}  // namespace sarbench::maps
