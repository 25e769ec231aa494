# Micro-benchmarks (Google Benchmark), built but never run by ctest (style lesson 9).
find_package(benchmark REQUIRED)
add_executable(planners_bench planners_bench.cpp)
target_link_libraries(planners_bench PRIVATE sarbench::planners sarbench::eval benchmark::benchmark)
set_target_properties(planners_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
sarbench_set_warnings(planners_bench)
sarbench_link_ompl_first(planners_bench)
