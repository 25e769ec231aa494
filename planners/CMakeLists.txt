sarbench_library(planners
  SOURCES
    src/planner.cpp
    src/params.cpp
    src/registry.cpp
    src/grid_engine.cpp
    src/grid_common.cpp
    src/astar.cpp
    src/bidirectional_astar.cpp
    src/kinodynamic_astar.cpp
    src/trajopt/bspline.cpp
    src/trajopt/costs.cpp
    src/trajopt/ego_optimizer.cpp
  PUBLIC_DEPS sarbench::core sarbench::maps Eigen3::Eigen)
