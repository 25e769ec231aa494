# World files and pictures: OctoMap .bt/.ot (read and written by sarbench's own code), point clouds through
# Open3D (.pcd/.ply), MovingAI (.3dmap), world specs ("forest:seed=1"), and PNG rendering through OpenCV. Kept
# apart from the world model (maps).
sarbench_library(maps_io
  SOURCES
    src/io.cpp
    src/io_octomap.cpp
    src/io_pointcloud.cpp
    src/ply_check.cpp
    src/io_movingai.cpp
    src/render.cpp
  PUBLIC_DEPS sarbench::core sarbench::maps
  PRIVATE_DEPS TBB::tbb Open3D::Open3D opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(sarbench_maps_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
