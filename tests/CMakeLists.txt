find_package(GTest REQUIRED)
include(GoogleTest)

# sarbench_test(NAME SOURCES... LIBS...): one GoogleTest executable; skipped tests show as skipped in ctest.
function(sarbench_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(${name} PRIVATE SARBENCH_DATA_DIR="${SARBENCH_DATA_DIR}"
                                             SARBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sarbench_set_warnings(${name})
  sarbench_link_ompl_first(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

sarbench_test(core_tests SOURCES core/atomic_file_test.cpp core/input_file_test.cpp core/suggest_test.cpp
  LIBS sarbench::core)

sarbench_test(maps_tests
  SOURCES
    maps/bit_grid_test.cpp
    maps/voxel_grid_test.cpp
    maps/collision_map_test.cpp
    maps/raycast_test.cpp
    maps/distance_field_test.cpp
    maps/generators_test.cpp
  LIBS sarbench::maps)

# OctoMap is the tests' independent reference for sarbench's .bt/.ot reader and .bt writer.
find_package(octomap REQUIRED)
sarbench_test(maps_io_tests
  SOURCES maps_io/io_test.cpp maps_io/shared_data_test.cpp maps_io/render_test.cpp
  LIBS sarbench::maps_io octomap octomath opencv_imgcodecs)
target_include_directories(maps_io_tests SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})



sarbench_test(planners_tests
  SOURCES
    planners/grid_search_test.cpp planners/bidir_bound_test.cpp
    planners/grid_engine_test.cpp
    planners/kinodynamic_astar_test.cpp
    planners/registry_test.cpp
    planners/conformance_test.cpp
    planners/trajopt/banded_cholesky_test.cpp
    planners/trajopt/bspline_test.cpp
    planners/trajopt/costs_test.cpp
    planners/trajopt/ego_optimizer_test.cpp
    planners/trajopt/verifier_test.cpp
  LIBS sarbench::planners sarbench::eval)

sarbench_test(eval_tests
  SOURCES
    eval/queries_test.cpp
    eval/benchmark_test.cpp
    eval/stats_test.cpp
    eval/suite_test.cpp
    eval/sweep_test.cpp
    eval/report_test.cpp
    eval/replay_test.cpp
    eval/verify_test.cpp eval/bidir_analysis_test.cpp
    eval/figures_test.cpp
  LIBS sarbench::eval SQLite::SQLite3 TBB::tbb)
# The sweep tests interrupt and resume the real binary.
target_compile_definitions(eval_tests PRIVATE SARBENCH_BIN="$<TARGET_FILE:sarbench>")
add_dependencies(eval_tests sarbench)

sarbench_test(sim_tests
  SOURCES sim/vehicle_map_test.cpp sim/sensor_test.cpp sim/latency_test.cpp sim/tracking_test.cpp
          sim/mission_test.cpp sim/mission_options_test.cpp
  LIBS sarbench::sim TBB::tbb)

sarbench_test(datasets_tests
  SOURCES datasets/coco_test.cpp datasets/voc_test.cpp datasets/yolo_test.cpp datasets/labels_test.cpp
          datasets/metrics_test.cpp datasets/tools_test.cpp datasets/detector_test.cpp
          datasets/report_test.cpp
  LIBS sarbench::datasets opencv_imgcodecs nlohmann_json::nlohmann_json TBB::tbb)

add_subdirectory(cli)
