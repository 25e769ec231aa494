#pragma once
// The engine shared by A*, Dijkstra and bidirectional A*: move tables, the neighbourhood bit mask,
// block-sparse node storage and the open lists with lazy re-push (a radix heap for consistent heuristics, a
// 4-ary heap for weighted A*). Private to planners/.

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <vector>

#include <sys/mman.h>

#include "sarbench/maps/collision_map.hpp"

namespace sarbench::planners::detail {

using maps::CollisionMap;
using maps::GridGeometry;
using maps::Index3;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;
constexpr double kSqrt3 = 1.7320508075688772;

/// Bit of neighbourhood cell (dx, dy, dz) in {-1, 0, 1}^3.
constexpr int nbit(int dx, int dy, int dz) {
  return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1);
}

struct Move {
  int dx, dy, dz;
  double cost;             ///< metres
  std::uint32_t required;  ///< neighbourhood cells that must be free
};

/// Moves for a connectivity; `required` holds the box the move spans (or only the target cell with
/// corner cutting). Index in the table is the parent code stored in nodes.
std::vector<Move> make_moves(int connectivity, bool corner_cutting, double resolution);

/// make_moves() for the last (connectivity, corner cutting, resolution) asked, rebuilt only when they change
/// (EGO runs many short segment searches with the same settings).
class MoveTable {
 public:
  const std::vector<Move>& get(int connectivity, bool corner_cutting, double resolution) {
    if (moves_.empty() || connectivity != connectivity_ || corner_cutting != corner_cutting_ ||
        resolution != resolution_) {
      moves_ = make_moves(connectivity, corner_cutting, resolution);
      connectivity_ = connectivity;
      corner_cutting_ = corner_cutting;
      resolution_ = resolution;
    }
    return moves_;
  }

 private:
  std::vector<Move> moves_;
  int connectivity_ = 0;
  bool corner_cutting_ = false;
  double resolution_ = 0;
};

/// A node as the searches see it (a copy; the store keeps its fields in separate arrays).
struct Node {
  double g;
  int x, y, z;
  std::uint8_t parent;  ///< move index that reached this node; 255 = source
  std::uint8_t state;   ///< bit 0: closed, bit 1: expanded at least once
};
constexpr std::uint8_t kNoParent = 255;
constexpr std::uint8_t kClosed = 1, kExpanded = 2;

/// A zero-filled array of block ids, one per 8x8x8 block of the map. Up to kEagerBytes it is an ordinary
/// allocation; above, anonymous memory whose pages the kernel maps (zeroed) on first use, so a short query
/// on a large map costs the pages it touches, not a table of the whole map (a 640 m forest's is 9.8 MiB,
/// zeroed before its first query).
class BlockTable {
 public:
  static constexpr std::size_t kEagerBytes = std::size_t{256} << 10;
  static constexpr int kPageShift = 10;  ///< 4 KiB pages of 1024 entries

  BlockTable() = default;
  BlockTable(const BlockTable&) = delete;
  BlockTable& operator=(const BlockTable&) = delete;
  ~BlockTable() { release(); }

  /// True when a table of n entries is mapped lazily rather than allocated whole.
  static bool lazy(std::size_t n) { return n * sizeof(std::uint32_t) > kEagerBytes; }

  /// n entries, all zero.
  void assign_zero(std::size_t n) {
    release();
    size_ = n;
    if (!lazy(n)) {
      eager_.assign(n, 0);
      data_ = eager_.data();
      return;
    }
    bytes_ = n * sizeof(std::uint32_t);
    void* p =
        ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<std::uint32_t*>(p);
  }
  std::uint32_t* data() { return data_; }
  const std::uint32_t* data() const { return data_; }
  std::uint32_t& operator[](std::size_t i) { return data_[i]; }
  std::uint32_t operator[](std::size_t i) const { return data_[i]; }
  std::size_t size() const { return size_; }
  /// Bytes a search touching the entries `touched` needs: the whole table when it is allocated eagerly,
  /// else the pages holding those entries.
  std::size_t bytes_needed(const std::vector<std::uint32_t>& touched) const {
    if (bytes_ == 0) return size_ * sizeof(std::uint32_t);
    std::vector<std::uint32_t> pages;
    pages.reserve(touched.size());
    for (const std::uint32_t t : touched) pages.push_back(t >> kPageShift);
    std::sort(pages.begin(), pages.end());
    return static_cast<std::size_t>(std::unique(pages.begin(), pages.end()) - pages.begin()) *
           (std::size_t{sizeof(std::uint32_t)} << kPageShift);
  }

 private:
  void release() {
    if (bytes_ > 0) ::munmap(data_, bytes_);
    bytes_ = 0;
    eager_.clear();
    data_ = nullptr;
    size_ = 0;
  }
  std::vector<std::uint32_t> eager_;
  std::uint32_t* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t bytes_ = 0;  ///< mapped bytes (0: eager)
};

/// Node records in 8x8x8 blocks allocated on first touch; reset() between queries clears only the
/// blocks the last query touched. A slot is (block id << 9) | index in block. Inside a block the fields
/// are separate arrays: a neighbour check reads only g (8 per cache line), and parent and state are
/// written only when a node improves.
class NodeStore {
 public:
  static constexpr int kShift = 3, kSide = 1 << kShift, kMask = kSide - 1, kBlock = kSide * kSide * kSide;
  static constexpr int kLocalBits = 3 * kShift;
  struct Block {
    std::array<double, kBlock> g;
    std::array<std::uint8_t, kBlock> parent;
    std::array<std::uint8_t, kBlock> state;
    int x0, y0, z0;
  };

  void reset(const GridGeometry& g) {
    const Index3 nb((g.size.x() + kMask) >> kShift, (g.size.y() + kMask) >> kShift,
                    (g.size.z() + kMask) >> kShift);
    if (nb != blocks_dim_) {
      blocks_dim_ = nb;
      table_.assign_zero(layout(nb));
    } else {
      for (const std::uint32_t t : touched_) table_[t] = 0;
    }
    touched_.clear();
    used_ = 0;
  }

  Block& block_of(std::uint32_t slot) { return *pool_[slot >> kLocalBits]; }
  static int local_of(std::uint32_t slot) { return static_cast<int>(slot & (kBlock - 1)); }
  double& g(std::uint32_t slot) { return block_of(slot).g[local_of(slot)]; }
  std::uint8_t& state(std::uint32_t slot) { return block_of(slot).state[local_of(slot)]; }
  std::uint8_t& parent(std::uint32_t slot) { return block_of(slot).parent[local_of(slot)]; }
  Node node(std::uint32_t slot) {
    const Block& b = block_of(slot);
    const int l = local_of(slot);
    return Node{b.g[l],      b.x0 + (l & kMask), b.y0 + ((l >> kShift) & kMask), b.z0 + (l >> (2 * kShift)),
                b.parent[l], b.state[l]};
  }

  /// Slot of (x, y, z) if its block was touched, else -1.
  std::int64_t find(int x, int y, int z) const {
    const std::uint32_t b = table_[block_index(x, y, z)];
    return b == 0 ? -1
                  : static_cast<std::int64_t>(((b - 1) << kLocalBits) |
                                              static_cast<std::uint32_t>(local(x, y, z)));
  }
  /// Slot of the node at (x, y, z), allocating its block (g = infinity) if needed.
  std::uint32_t touch(int x, int y, int z) {
    const std::size_t bi = block_index(x, y, z);
    std::uint32_t b = table_[bi];
    if (b == 0) b = allocate(bi, x & ~kMask, y & ~kMask, z & ~kMask);
    return ((b - 1) << kLocalBits) | static_cast<std::uint32_t>(local(x, y, z));
  }

  /// touch() for the 26 neighbours (x + dx, y + dy, z + dz) of one node near its block's faces: each axis
  /// gives, for d = -1, 0, 1, a block-index step and the local index bits, so a neighbour's slot costs
  /// three table reads and a lookup of its block. The block table's address is a member here, so it stays in
  /// a register across the byte stores of an expansion (a uint8_t store may alias any member of the store).
  /// Inlined, with the allocation out of line. Valid until the next reset().
  class Around {
   public:
    Around(NodeStore& s, int x, int y, int z) : s_(s), table_(s.table_.data()), x_(x), y_(y), z_(z) {
      bi0_ = static_cast<std::ptrdiff_t>(s.block_index(x, y, z));
      if (s.tiled_) [[unlikely]] {
        // Blocks -1 and nb have entries (padding), so a neighbour outside the map needs no test; its step
        // is never used, as a move out of the map is blocked.
        const std::array<int, 3> v{x, y, z};
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t* off = s.offsets_[k].data() + 1;
          const auto here = static_cast<std::ptrdiff_t>(off[v[k] >> kShift]);
          for (int d = -1; d <= 1; ++d)
            step_[k][d + 1] = static_cast<std::ptrdiff_t>(off[(v[k] + d) >> kShift]) - here;
        }
      } else {
        const auto nx = static_cast<std::ptrdiff_t>(s.blocks_dim_.x());
        const auto nxy = nx * s.blocks_dim_.y();
        for (int d = -1; d <= 1; ++d) {
          step_[0][d + 1] = ((x + d) >> kShift) - (x >> kShift);
          step_[1][d + 1] = (((y + d) >> kShift) - (y >> kShift)) * nx;
          step_[2][d + 1] = (((z + d) >> kShift) - (z >> kShift)) * nxy;
        }
      }
      for (int d = -1; d <= 1; ++d) {
        bits_[0][d + 1] = static_cast<std::uint32_t>((x + d) & kMask);
        bits_[1][d + 1] = static_cast<std::uint32_t>(((y + d) & kMask) << kShift);
        bits_[2][d + 1] = static_cast<std::uint32_t>(((z + d) & kMask) << (2 * kShift));
      }
    }
    [[gnu::always_inline]] std::uint32_t operator()(int dx, int dy, int dz) const {
      const std::size_t bi =
          static_cast<std::size_t>(bi0_ + step_[0][dx + 1] + step_[1][dy + 1] + step_[2][dz + 1]);
      std::uint32_t b = table_[bi];
      if (b == 0) [[unlikely]]
        b = s_.allocate(bi, (x_ + dx) & ~kMask, (y_ + dy) & ~kMask, (z_ + dz) & ~kMask);
      return ((b - 1) << kLocalBits) | bits_[0][dx + 1] | bits_[1][dy + 1] | bits_[2][dz + 1];
    }

   private:
    NodeStore& s_;
    const std::uint32_t* table_;
    int x_, y_, z_;
    std::ptrdiff_t bi0_;
    std::array<std::array<std::ptrdiff_t, 3>, 3> step_;
    std::array<std::array<std::uint32_t, 3>, 3> bits_;
  };
  /// Blocks by the id in a slot's high bits; valid until the next allocation.
  const std::unique_ptr<Block>* blocks() const { return pool_.data(); }

  static int local(int x, int y, int z) {
    return (x & kMask) | ((y & kMask) << kShift) | ((z & kMask) << (2 * kShift));
  }
  /// What this search needs: the block table (on a large map, the table's pages it touched), the blocks it
  /// touched and their list. Sizes, not capacities, so the figure does not depend on the searches this store
  /// served before.
  std::int64_t memory_bytes() const {
    return static_cast<std::int64_t>(table_.bytes_needed(touched_) + used_ * sizeof(Block) +
                                     touched_.size() * sizeof(std::uint32_t));
  }

 private:
  std::size_t block_index(int x, int y, int z) const {
    if (tiled_) [[unlikely]]
      return tiled_index(x, y, z);
    return (static_cast<std::size_t>(z >> kShift) * blocks_dim_.y() + static_cast<std::size_t>(y >> kShift)) *
               blocks_dim_.x() +
           static_cast<std::size_t>(x >> kShift);
  }
  [[gnu::noinline]] std::size_t tiled_index(int x, int y, int z) const {
    return static_cast<std::size_t>(offsets_[0][static_cast<std::size_t>(x >> kShift) + 1]) +
           offsets_[1][static_cast<std::size_t>(y >> kShift) + 1] +
           offsets_[2][static_cast<std::size_t>(z >> kShift) + 1];
  }
  /// Sets the table's layout for nb blocks and returns its size. A table small enough to allocate whole is
  /// row-major (x fastest); a lazy one is tiled, each 4 KiB page a box of 1024 blocks (as cubic as the map
  /// allows), so a local query touches a few pages rather than one per row of blocks it crosses; a block's
  /// entry is then the sum of one offset per axis.
  std::size_t layout(const Index3& nb) {
    const std::size_t whole = static_cast<std::size_t>(nb.x()) * nb.y() * nb.z();
    tiled_ = BlockTable::lazy(whole);  // tiling only pads, so the padded table is lazy too
    if (!tiled_) return whole;         // row-major, block_index's own formula
    const auto pow2_at_least = [](int n) {
      return static_cast<int>(std::bit_ceil(static_cast<unsigned>(n)));
    };
    Index3 tile;
    tile.z() = std::min(8, pow2_at_least(nb.z()));
    tile.y() =
        std::min(pow2_at_least(nb.y()),
                 static_cast<int>(std::bit_floor(static_cast<unsigned>(std::sqrt(1024.0 / tile.z())))));
    tile.x() = 1024 / (tile.y() * tile.z());
    const Index3 tiles((nb.x() + tile.x() - 1) / tile.x(), (nb.y() + tile.y() - 1) / tile.y(),
                       (nb.z() + tile.z() - 1) / tile.z());
    const std::size_t tile_size = static_cast<std::size_t>(tile.x()) * tile.y() * tile.z();
    // Within a tile: x fastest, then y, then z; tiles in the same order.
    const std::array<std::size_t, 3> inner{1, static_cast<std::size_t>(tile.x()),
                                           static_cast<std::size_t>(tile.x()) * tile.y()};
    const std::array<std::size_t, 3> outer{tile_size, tile_size * tiles.x(),
                                           tile_size * tiles.x() * tiles.y()};
    for (int k = 0; k < 3; ++k) {
      offsets_[k].assign(static_cast<std::size_t>(nb[k]) + 2, 0);
      for (int b = 0; b < nb[k]; ++b)
        offsets_[k][static_cast<std::size_t>(b) + 1] =
            static_cast<std::uint32_t>(static_cast<std::size_t>(b / tile[k]) * outer[k] +
                                       static_cast<std::size_t>(b % tile[k]) * inner[k]);
    }
    return tile_size * tiles.x() * tiles.y() * tiles.z();
  }
  [[gnu::noinline]] std::uint32_t allocate(std::size_t bi, int x0, int y0, int z0) {
    if (used_ == pool_.size()) pool_.push_back(std::make_unique<Block>());
    Block& blk = *pool_[used_];
    blk.g.fill(kInf);
    blk.parent.fill(kNoParent);
    blk.state.fill(0);
    blk.x0 = x0;
    blk.y0 = y0;
    blk.z0 = z0;
    ++used_;
    table_[bi] = static_cast<std::uint32_t>(used_);
    touched_.push_back(static_cast<std::uint32_t>(bi));
    return static_cast<std::uint32_t>(used_);
  }

  Index3 blocks_dim_ = Index3::Constant(-1);
  std::array<std::vector<std::uint32_t>, 3> offsets_;  ///< per axis, blocks -1 .. nb: entry offsets
  bool tiled_ = false;
  BlockTable table_;
  std::vector<std::unique_ptr<Block>> pool_;
  std::size_t used_ = 0;
  std::vector<std::uint32_t> touched_;
};

/// 16-byte open-list entry: f, a tie-break key (smaller first) and the node's slot.
struct OpenEntry {
  double f;
  float tie;
  std::uint32_t slot;
};
static_assert(sizeof(OpenEntry) == 16);

/// 4-ary min-heap on (f, tie): four children share a cache line, half the levels of a binary heap.
class OpenList {
 public:
  void clear() { heap_.clear(); }
  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  const OpenEntry& top() const { return heap_.front(); }
  void push(const OpenEntry& e) {
    std::size_t i = heap_.size();
    heap_.push_back(e);
    while (i > 0) {
      const std::size_t p = (i - 1) >> 2;
      if (!less(e, heap_[p])) break;
      heap_[i] = heap_[p];
      i = p;
    }
    heap_[i] = e;
  }
  void pop() {
    const OpenEntry last = heap_.back();
    heap_.pop_back();
    const std::size_t n = heap_.size();
    if (n == 0) return;
    std::size_t i = 0;
    for (;;) {
      const std::size_t c = 4 * i + 1;
      if (c >= n) break;
      std::size_t best = c;
      const std::size_t end = std::min(c + 4, n);
      for (std::size_t k = c + 1; k < end; ++k)
        if (less(heap_[k], heap_[best])) best = k;
      if (!less(heap_[best], last)) break;
      heap_[i] = heap_[best];
      i = best;
    }
    heap_[i] = last;
  }

 private:
  static bool less(const OpenEntry& a, const OpenEntry& b) {
    return a.f < b.f || (a.f == b.f && a.tie < b.tie);
  }
  std::vector<OpenEntry> heap_;
};

/// Monotone priority queue for consistent heuristics (a radix heap, Ahuja et al. 1990, over the bit
/// patterns of non-negative doubles, which order like the doubles). Keys below the last minimum (a
/// rounding error of one ulp when f(child) is computed as g + c + h) are raised to it.
///
/// Entries with the current minimum key wait in bucket 0, ordered by the tie key; among equal ties the
/// entry pushed last leaves first. Bucket 0 is where the time goes on maps with wide plateaus of equal f
/// (DA1: 5,800 entries on average at a pop), and on a plateau a push is nearly always a new extreme: with
/// high-g tie-breaking each child of the node just expanded has the largest g (the smallest tie key), with
/// low-g the largest tie key. So bucket 0 is a sorted deque, smallest tie key at the back: both cases are
/// O(1) at an end, any other push a binary search and a move of the shorter side. Its entries drop the f they
/// share: 8 bytes.
///
/// Most entries go stale (A* on Complex pushes 4.4 per expansion): the node was reached again more cheaply
/// and the better entry, with a lower f, closed it first. Given the search's node store, entries of closed
/// nodes are dropped as they come down to bucket 0, before they are sorted; the pop order of the others
/// does not change.
class RadixHeap {
 public:
  void clear() {
    for (auto& b : buckets_) b.clear();
    min_bucket_.clear();
    batch_.clear();
    last_ = 0;
    size_ = 0;
  }
  /// With a store, entries of nodes it has closed are dropped when they reach the minimum bucket (they would
  /// only be popped and skipped), before they are sorted.
  void drop_closed_of(NodeStore* store) { store_ = store; }
  /// Not const: drops closed entries at the minimum first.
  bool empty() {
    settle();
    return size_ == 0;
  }
  std::size_t size() const { return size_; }
  OpenEntry top() {
    settle();
    const MinEntry& e = min_bucket_.back();
    return OpenEntry{std::bit_cast<double>(last_), e.tie, e.slot};
  }
  void push(OpenEntry e) {
    std::uint64_t k = key(e.f);
    if (k < last_) {
      k = last_;
      e.f = std::bit_cast<double>(k);
    }
    place(e, k);
    ++size_;
  }
  void pop() {
    settle();
    min_bucket_.pop_back();
    --size_;
  }

 private:
  struct MinEntry {
    float tie;
    std::uint32_t slot;
  };
  static std::uint64_t key(double f) { return std::bit_cast<std::uint64_t>(f); }
  /// The bucket of a key above last_: the highest bit where the two differ.
  std::vector<OpenEntry>& bucket(std::uint64_t k) { return buckets_[64 - std::countl_zero(k ^ last_)]; }
  void place(const OpenEntry& e, std::uint64_t k) {
    if (k == last_)
      insert_min(MinEntry{e.tie, e.slot});
    else
      bucket(k).push_back(e);
  }
  // Bucket 0 is sorted by decreasing tie; e goes after every entry with a tie >= its own.
  void insert_min(const MinEntry& e) {
    if (min_bucket_.empty() || e.tie <= min_bucket_.back().tie) {
      min_bucket_.push_back(e);
    } else if (e.tie > min_bucket_.front().tie) {
      min_bucket_.push_front(e);
    } else {
      const auto at = std::partition_point(min_bucket_.begin(), min_bucket_.end(),
                                           [&](const MinEntry& m) { return m.tie >= e.tie; });
      min_bucket_.insert(at, e);
    }
  }
  // Makes the minimum bucket non-empty, unless the heap is empty (a refill can drop every entry it brings
  // down).
  void settle() {
    while (min_bucket_.empty() && size_ > 0) refill();
  }
  // Moves the lowest non-empty bucket down around its minimum.
  void refill() {
    std::size_t b = 1;
    while (buckets_[b].empty()) ++b;
    std::vector<OpenEntry>& src = buckets_[b];
    std::uint64_t m = key(src[0].f);
    for (const OpenEntry& e : src) m = std::min(m, key(e.f));
    last_ = m;
    // Every entry lands in a bucket below b (its key agrees with the new minimum above bit b), so src can
    // be read in place and cleared, keeping its capacity for the next query. The entries with the new
    // minimum are sorted at once (stable: in push order among equal ties, the last pushed at the back).
    batch_.clear();
    for (const OpenEntry& e : src) {
      const std::uint64_t k = key(e.f);
      if (k == last_) {
        if (store_ && (store_->state(e.slot) & kClosed))
          --size_;
        else
          batch_.push_back(MinEntry{e.tie, e.slot});
      } else
        bucket(k).push_back(e);
    }
    src.clear();
    sort_batch();
    min_bucket_.assign(batch_.begin(), batch_.end());
  }
  // Sorts batch_ by decreasing tie, stable, on the tie's bits mapped to an unsigned order like -tie:
  // insertion sort when short, std::sort on 64-bit keys (that order above the entry's position) up to 1024
  // entries, a byte-wise LSD radix sort above (a pass skipped when every key shares its byte). Chosen by
  // instruction counts (callgrind) on Complex (short batches) and DA1 (long ones).
  void sort_batch() {
    const std::size_t n = batch_.size();
    if (n < 32) {
      for (std::size_t i = 1; i < n; ++i) {
        const MinEntry e = batch_[i];
        std::size_t j = i;
        for (; j > 0 && batch_[j - 1].tie < e.tie; --j) batch_[j] = batch_[j - 1];
        batch_[j] = e;
      }
      return;
    }
    const auto order = [](float tie) {
      const std::uint32_t u = std::bit_cast<std::uint32_t>(tie);
      return ~(u & 0x80000000U ? ~u : u | 0x80000000U);  // increasing in -tie
    };
    scratch_.resize(n);
    if (n < 1024) {
      keys_.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        keys_[i] = (static_cast<std::uint64_t>(order(batch_[i].tie)) << 32) | i;
      std::sort(keys_.begin(), keys_.end());
      for (std::size_t i = 0; i < n; ++i) scratch_[i] = batch_[keys_[i] & 0xffffffffU];
      batch_.swap(scratch_);
      return;
    }
    std::vector<MinEntry>* from = &batch_;
    std::vector<MinEntry>* to = &scratch_;
    for (int shift = 0; shift < 32; shift += 8) {
      std::array<std::uint32_t, 257> count{};
      for (const MinEntry& e : *from) ++count[((order(e.tie) >> shift) & 255U) + 1];
      if (std::find(count.begin() + 1, count.end(), n) != count.end()) continue;  // one byte value: in order
      for (std::size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
      for (const MinEntry& e : *from) (*to)[count[(order(e.tie) >> shift) & 255U]++] = e;
      std::swap(from, to);
    }
    if (from != &batch_) batch_.swap(scratch_);
  }

  std::deque<MinEntry> min_bucket_;  ///< bucket 0: key == last_
  std::vector<MinEntry> batch_, scratch_;
  std::vector<std::uint64_t> keys_;
  std::array<std::vector<OpenEntry>, 65> buckets_;  ///< [0] unused
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
  NodeStore* store_ = nullptr;
};

/// The octile (26- and 18-connectivity) or Manhattan (6-connectivity) distance to a target voxel in
/// metres, or 0 without a heuristic (Dijkstra): admissible and consistent for the move costs above.
struct Heuristic {
  int tx = 0, ty = 0, tz = 0;
  double res = 1.0;
  bool on = true, manhattan = false;
  double operator()(int x, int y, int z) const {
    if (!on) return 0.0;
    const double a = std::abs(x - tx), b = std::abs(y - ty), c = std::abs(z - tz);
    if (manhattan) return (a + b + c) * res;
    const double lo = std::min({a, b, c}), hi = std::max({a, b, c}), mid = a + b + c - lo - hi;
    return (kSqrt3 * lo + kSqrt2 * (mid - lo) + (hi - mid)) * res;
  }
};

struct SearchConfig {
  const CollisionMap* map = nullptr;
  const std::vector<Move>* moves = nullptr;
  bool heuristic = true;
  bool manhattan = false;  ///< 6-connectivity
  double weight = 1.0;
  bool high_g = true;
  bool reopen_closed = false;  ///< weighted A*: closed nodes may improve
};

/// What orders a side's open list: f = g + w h (A*), MM's max(f, g_scale g), or DIBBS's
/// f-bar = 2 g + h(n, target) - h(n, source). All three are monotone along paths under a consistent h.
enum class OpenKey { kF, kMm, kDibbs };

/// One direction of a search: node store, open list (RadixHeap for consistent heuristics, OpenList for
/// weighted A*), heuristic toward `target`, keyed by kKey (MM: set_g_scale, 2 for MM, 1/p and 1/(1-p) for
/// fMM's sides); the keys stay monotone along paths, so the radix heap applies to all three.
template <class Open, OpenKey kKey = OpenKey::kF>
class SearchSide {
 public:
  using Config = SearchConfig;

  void start(const Config& c, const Index3& source, const Index3& target) {
    cfg_ = c;
    h_ =
        Heuristic{target.x(), target.y(), target.z(), c.map->geometry().resolution, c.heuristic, c.manhattan};
    h_source_ =
        Heuristic{source.x(), source.y(), source.z(), c.map->geometry().resolution, c.heuristic, c.manhattan};
    store_.reset(c.map->geometry());
    open_.clear();
    if constexpr (std::is_same_v<Open, RadixHeap>) open_.drop_closed_of(c.reopen_closed ? nullptr : &store_);
    expansions_ = generated_ = reexpansions_ = 0;
    peak_open_ = 0;
    // Offsets of each move inside a block, for nodes whose neighbours all lie in their own block.
    offsets_.clear();
    for (const Move& m : *c.moves)
      offsets_.push_back(m.dx + m.dy * NodeStore::kSide + m.dz * NodeStore::kSide * NodeStore::kSide);
    const std::uint32_t slot = store_.touch(source.x(), source.y(), source.z());
    store_.g(slot) = 0.0;
    store_.parent(slot) = kNoParent;
    push(slot, 0.0, h(source.x(), source.y(), source.z()));
  }

  /// MM's g factor (before start()).
  void set_g_scale(double s) { g_scale_ = s; }

  /// Admissible, consistent distance to the target in metres (unweighted).
  double h(int x, int y, int z) const { return h_(x, y, z); }

  /// Drops entries of closed nodes from the top. Returns false if the open list is empty.
  /// Stale entries (pushed before the node's g improved) need no test of their own: the improved entry
  /// has a lower f and leaves the open list first, closing the node, so a stale entry always meets a
  /// closed node. (This also holds with reopening in weighted A*, and it keeps entries whose key the
  /// radix heap raised by an ulp.)
  bool clean_top() {
    while (!open_.empty()) {
      if (store_.state(open_.top().slot) & kClosed) {
        open_.pop();
        continue;
      }
      return true;
    }
    return false;
  }
  /// Best key on the open list, f (MM: its priority; infinity when empty).
  double top_f() { return clean_top() ? open_.top().f : kInf; }

  /// Pops the best open node and closes it. Returns false when the open list is empty.
  bool pop(std::uint32_t& slot) {
    if (!clean_top()) return false;
    slot = open_.top().slot;
    open_.pop();
    std::uint8_t& st = store_.state(slot);
    if (st & kExpanded) ++reexpansions_;
    st |= kClosed | kExpanded;
    ++expansions_;
    return true;
  }
  /// Pops the best open entry without closing its node (NBS moves it to its ready list). Returns false when
  /// the open list is empty.
  bool take(std::uint32_t& slot) {
    if (!clean_top()) return false;
    slot = open_.top().slot;
    open_.pop();
    return true;
  }
  /// Closes the node in `slot` and counts its expansion (then expand() it).
  void close(std::uint32_t slot) {
    std::uint8_t& st = store_.state(slot);
    if (st & kExpanded) ++reexpansions_;
    st |= kClosed | kExpanded;
    ++expansions_;
  }
  bool closed(std::uint32_t slot) { return store_.state(slot) & kClosed; }

  /// Generates the neighbours of the node in `slot`. on_improve(x, y, z, g) is called for every node whose
  /// g improved.
  ///
  /// Everything the loops read is first copied into locals: the stores of parent and state bytes may alias
  /// any member, so member reads in the loops would be repeated after each of them.
  template <class OnImprove>
  void expand(std::uint32_t slot, OnImprove&& on_improve) {
    const Node cur = store_.node(slot);
    const int x = cur.x, y = cur.y, z = cur.z;
    const std::uint32_t blocked = cfg_.map->blocked_around(x, y, z);
    const Move* const moves = cfg_.moves->data();
    const std::size_t num_moves = cfg_.moves->size();
    const int* const offsets = offsets_.data();
    const bool inside = static_cast<unsigned>((x & NodeStore::kMask) - 1) < NodeStore::kSide - 2 &&
                        static_cast<unsigned>((y & NodeStore::kMask) - 1) < NodeStore::kSide - 2 &&
                        static_cast<unsigned>((z & NodeStore::kMask) - 1) < NodeStore::kSide - 2;
    // First pass: find the legal neighbours and prefetch their records, so the cache misses overlap;
    // second pass: relax them.
    std::array<std::uint32_t, 26> slots;
    std::array<std::uint8_t, 26> which;
    int count = 0;
    if (inside) {
      const NodeStore::Block& blk = store_.block_of(slot);
      const std::uint32_t base = slot & ~static_cast<std::uint32_t>(NodeStore::kBlock - 1);
      const int local = NodeStore::local_of(slot);
      for (std::size_t m = 0; m < num_moves; ++m) {
        if (blocked & moves[m].required) continue;
        const int nl = local + offsets[m];
        __builtin_prefetch(&blk.g[nl], 1);
        slots[count] = base | static_cast<std::uint32_t>(nl);
        which[count++] = static_cast<std::uint8_t>(m);
      }
    } else {
      const NodeStore::Around around(store_, x, y, z);
      for (std::size_t m = 0; m < num_moves; ++m) {
        const Move& mv = moves[m];
        if (blocked & mv.required) continue;
        const std::uint32_t ns = around(mv.dx, mv.dy, mv.dz);
        __builtin_prefetch(&store_.g(ns), 1);
        slots[count] = ns;
        which[count++] = static_cast<std::uint8_t>(m);
      }
    }
    const std::unique_ptr<NodeStore::Block>* const blocks = store_.blocks();  // no allocation below
    const Heuristic h = h_;
    const double weight = cfg_.weight, g_scale = kKey == OpenKey::kMm ? g_scale_ : 0.0;
    const bool high_g = cfg_.high_g, reopen = cfg_.reopen_closed;
    std::int64_t pushed = 0;
    for (int k = 0; k < count; ++k) {
      const std::size_t m = which[k];
      const Move& mv = moves[m];
      const std::uint32_t ns = slots[k];
      NodeStore::Block& nb = *blocks[ns >> NodeStore::kLocalBits];
      const int nl = NodeStore::local_of(ns);
      const double ng = cur.g + mv.cost;
      if (ng >= nb.g[nl]) continue;
      if (nb.state[nl] & kClosed) {
        if (!reopen) continue;
        nb.state[nl] &= static_cast<std::uint8_t>(~kClosed);
      }
      nb.g[nl] = ng;
      nb.parent[nl] = static_cast<std::uint8_t>(m);
      const int nx = x + mv.dx, ny = y + mv.dy, nz = z + mv.dz;
      double hb = 0.0;
      if constexpr (kKey == OpenKey::kDibbs) hb = h_source_(nx, ny, nz);
      open_.push(entry(ns, ng, h(nx, ny, nz), hb, weight, g_scale, high_g));
      ++pushed;
      on_improve(nx, ny, nz, ng);
    }
    // The open list only grew during this expansion: its peak is now.
    generated_ += pushed;
    peak_open_ = std::max(peak_open_, static_cast<std::int64_t>(open_.size()));
  }

  Node node(std::uint32_t slot) { return store_.node(slot); }
  /// g of a node, infinity if never reached.
  double g_of(int x, int y, int z) {
    const std::int64_t s = store_.find(x, y, z);
    return s < 0 ? kInf : store_.g(static_cast<std::uint32_t>(s));
  }
  /// Whether (x, y, z) has been expanded and not reopened.
  bool closed_at(int x, int y, int z) {
    const std::int64_t s = store_.find(x, y, z);
    return s >= 0 && (store_.state(static_cast<std::uint32_t>(s)) & kClosed);
  }
  /// Voxels from the source to (x, y, z).
  std::vector<Index3> path_to(int x, int y, int z) {
    std::vector<Index3> out;
    Index3 c(x, y, z);
    for (;;) {
      out.push_back(c);
      const std::uint8_t par = store_.parent(static_cast<std::uint32_t>(store_.find(c.x(), c.y(), c.z())));
      if (par == kNoParent) break;
      const Move& mv = (*cfg_.moves)[par];
      c -= Index3(mv.dx, mv.dy, mv.dz);
    }
    std::reverse(out.begin(), out.end());
    return out;
  }

  std::int64_t expansions() const { return expansions_; }
  std::int64_t generated() const { return generated_; }
  std::int64_t reexpansions() const { return reexpansions_; }
  std::int64_t peak_open() const { return peak_open_; }
  std::size_t open_size() const { return open_.size(); }
  /// Node storage plus the open list at its peak (entries, not retained capacity): deterministic.
  std::int64_t memory_bytes() const {
    return store_.memory_bytes() + peak_open_ * static_cast<std::int64_t>(sizeof(OpenEntry));
  }

 private:
  /// The open-list entry of a node reached at cost g: key f = g + weight h (MM: max(f, g_scale g)), tie key
  /// -g (high-g first) or g.
  static OpenEntry entry(std::uint32_t slot, double g, double hv, double hb, double weight, double g_scale,
                         bool high_g) {
    double key = g + weight * hv;
    if constexpr (kKey == OpenKey::kMm) key = std::max(key, g_scale * g);
    if constexpr (kKey == OpenKey::kDibbs) key = 2 * g + hv - hb;
    return OpenEntry{key, static_cast<float>(high_g ? -g : g), slot};
  }
  void push(std::uint32_t slot, double g, double hv) {
    open_.push(entry(slot, g, hv, 0.0, cfg_.weight, g_scale_, cfg_.high_g));  // the source: h_source = 0
    ++generated_;
    if (static_cast<std::int64_t>(open_.size()) > peak_open_)
      peak_open_ = static_cast<std::int64_t>(open_.size());
  }

  Config cfg_;
  Heuristic h_, h_source_;  ///< toward the target; toward the source (DIBBS)
  NodeStore store_;
  Open open_;
  std::vector<int> offsets_;
  std::int64_t expansions_ = 0, generated_ = 0, reexpansions_ = 0, peak_open_ = 0;
  double g_scale_ = 0.0;
};

}  // namespace sarbench::planners::detail
