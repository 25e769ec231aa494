#include "sarbench/sim/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sarbench/maps/distance_field.hpp"

namespace sarbench::sim {

using maps::Index3;

Clearance::Clearance(const maps::VoxelGrid& truth) : g_(truth.geometry()) {
  const maps::DistanceField f(g_, truth.occupied_bits(), Index3::Zero(), g_.size - Index3::Ones(), 2.0);
  d_.resize(static_cast<std::size_t>(g_.num_voxels()));
  q_.resize(d_.size());
  unit_ = g_.resolution / 8.0;
  for (int z = 0; z < g_.size.z(); ++z)
    for (int y = 0; y < g_.size.y(); ++y)
      for (int x = 0; x < g_.size.x(); ++x) {
        const std::size_t k = index(Index3(x, y, z));
        d_[k] = static_cast<float>(f.at(Index3(x, y, z)));
        q_[k] = static_cast<std::uint8_t>(std::clamp(std::floor(d_[k] / unit_), 0.0, 255.0));
        if ((q_[k] == 0) != truth.occupied(Index3(x, y, z)))  // the ray tracer reads occupancy here
          throw std::logic_error("clearance field: a zero lower bound must mean an occupied voxel");
      }
}

}  // namespace sarbench::sim
