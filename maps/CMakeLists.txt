sarbench_library(maps
  SOURCES
    src/bit_grid.cpp
    src/voxel_grid.cpp
    src/collision_map.cpp
    src/raycast.cpp
    src/distance_field.cpp
    src/generators.cpp
    src/io.cpp
    src/io_octomap.cpp
    src/io_pointcloud.cpp
    src/io_movingai.cpp
    src/render.cpp
  PUBLIC_DEPS sarbench::core Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb octomap octomath Open3D::Open3D opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(sarbench_maps SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
