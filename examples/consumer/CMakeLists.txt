# A program that embeds sarbench: find the installed package, link the planners and the world loader.
#   cmake -S examples/consumer -B /tmp/consumer -DCMAKE_PREFIX_PATH=<sarbench prefix> && cmake --build /tmp/consumer
cmake_minimum_required(VERSION 3.25)
project(sarbench_consumer LANGUAGES CXX)
find_package(sarbench 0.1 REQUIRED)
add_executable(plan_forest plan_forest.cpp)
target_compile_features(plan_forest PRIVATE cxx_std_20)
target_link_libraries(plan_forest PRIVATE sarbench::planners sarbench::maps_io)
