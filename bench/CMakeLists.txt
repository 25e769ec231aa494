# Micro-benchmarks (Google Benchmark), built but never run by ctest (style lesson 9).
find_package(benchmark REQUIRED)
