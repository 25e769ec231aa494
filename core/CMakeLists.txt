sarbench_library(core
  SOURCES src/atomic_file.cpp src/error.cpp src/input_file.cpp src/suggest.cpp
  PUBLIC_DEPS Eigen3::Eigen)
