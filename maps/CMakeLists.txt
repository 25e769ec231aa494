# The world model: voxel grids, the inflated collision map, ray casting, distance fields and the seeded
# generators. Eigen (and TBB inside), so that linking a planner pulls in no file-format library (those are maps_io).
sarbench_library(maps
  SOURCES
    src/bit_grid.cpp
    src/voxel_grid.cpp
    src/collision_map.cpp
    src/raycast.cpp
    src/distance_field.cpp
    src/generators.cpp
  PUBLIC_DEPS sarbench::core Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb)
