# OMPL 1.5 exports no imported target on Debian: wrap its variables (docs/build-notes.md).
find_package(ompl REQUIRED)
add_library(sarbench_ompl INTERFACE)
target_include_directories(sarbench_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(sarbench_ompl INTERFACE ${OMPL_LIBRARIES})
# libompl first among the shared libraries of every executable that links it, an embedding program's too
# (see sarbench_link_ompl_first in cmake/SarbenchHelpers.cmake: Open3D exports Eigen symbols OMPL's informed
# samplers would otherwise run in, and crash).
set(ompl_so ${OMPL_LIBRARIES})
list(FILTER ompl_so INCLUDE REGEX "libompl[^/]*$")
target_link_options(sarbench_ompl INTERFACE "LINKER:--push-state,--no-as-needed" ${ompl_so}
                    "LINKER:--pop-state")
set_target_properties(sarbench_ompl PROPERTIES EXPORT_NAME ompl)
if(SARBENCH_INSTALL)
  install(TARGETS sarbench_ompl EXPORT sarbench-targets COMPONENT development)
endif()

sarbench_library(planners
  SOURCES
    src/planner.cpp
    src/params.cpp
    src/registry.cpp
    src/grid_engine.cpp
    src/grid_common.cpp
    src/astar.cpp
    src/bidirectional_astar.cpp src/mm.cpp src/nbs.cpp src/dibbs.cpp src/bidir_bound.cpp
    src/kinodynamic_astar.cpp
    src/trajopt/bspline.cpp
    src/trajopt/costs.cpp
    src/trajopt/ego_optimizer.cpp
    src/trajopt/verifier.cpp
    src/ompl_planner.cpp
  PUBLIC_DEPS sarbench::core sarbench::maps Eigen3::Eigen
  PRIVATE_DEPS sarbench_ompl)
