#include "grid_engine.hpp"

namespace sarbench::planners::detail {

std::vector<Move> make_moves(int connectivity, bool corner_cutting, double resolution) {
  std::vector<Move> moves;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nnz = (dx != 0) + (dy != 0) + (dz != 0);
        if (nnz == 0) continue;
        if (connectivity == 6 && nnz > 1) continue;
        if (connectivity == 18 && nnz > 2) continue;
        std::uint32_t req = 0;
        if (corner_cutting) {
          req = 1U << nbit(dx, dy, dz);
        } else {
          // Every cell of the box spanned by (0,0,0) and (dx,dy,dz), except the source itself.
          for (int bz = std::min(0, dz); bz <= std::max(0, dz); ++bz)
            for (int by = std::min(0, dy); by <= std::max(0, dy); ++by)
              for (int bx = std::min(0, dx); bx <= std::max(0, dx); ++bx)
                if (bx != 0 || by != 0 || bz != 0) req |= 1U << nbit(bx, by, bz);
        }
        const double len = nnz == 1 ? 1.0 : nnz == 2 ? kSqrt2 : kSqrt3;
        moves.push_back(Move{dx, dy, dz, len * resolution, req});
      }
  return moves;
}

}  // namespace sarbench::planners::detail
