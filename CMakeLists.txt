cmake_minimum_required(VERSION 3.25)
project(sarbench VERSION 0.1.0 DESCRIPTION "Benchmarks for the autonomy stack of a search-and-rescue UAV" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SARBENCH_WERROR "Treat warnings in project code as errors" OFF)
# Tests, benchmarks and install rules default on only for a top-level build, not inside add_subdirectory().
option(SARBENCH_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(SARBENCH_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(SARBENCH_INSTALL "Generate install rules, the CMake package and the Debian packages" ${PROJECT_IS_TOP_LEVEL})
option(SARBENCH_SANITIZE "Build project code with AddressSanitizer and UBSan (scripts/sanitize)" OFF)
option(SARBENCH_FUZZ "Build the libFuzzer targets (tests/fuzz) with AddressSanitizer and UBSan; needs clang" OFF)
set(SARBENCH_DATA_DIR "" CACHE PATH "Shared data folder (../shared/data); the SARBENCH_DATA environment variable overrides it")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(SarbenchHelpers)

# Inside another project (add_subdirectory), the dependencies' imported targets must be visible to the parent
# directory too, where it links sarbench's static libraries and their link-only dependencies.
if(NOT PROJECT_IS_TOP_LEVEL)
  set(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL ON)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Open3D REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs objdetect dnn)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(simdjson REQUIRED)
find_package(yaml-cpp REQUIRED)

# Version and git commit, regenerated at every build (not only at configure time).
add_custom_target(sarbench_version_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${PROJECT_BINARY_DIR}/generated/version_info.cpp
          -DVERSION=${PROJECT_VERSION} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -DCXX_ID=${CMAKE_CXX_COMPILER_ID} -DCXX_VERSION=${CMAKE_CXX_COMPILER_VERSION}
          "-DCXX_FLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/GenerateVersion.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/version_info.cpp
  COMMENT "Recording version and git commit")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(SARBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SARBENCH_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Every project library is instrumented for coverage and both sanitizers; third-party libraries are not.
  # Assertions stay on (-UNDEBUG): nlohmann's const operator[] on a missing key is undefined behaviour that
  # no sanitizer sees, but it asserts.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SARBENCH_SANITIZE)
  # The unit tests and the CLI under both sanitizers (scripts/sanitize); a finding aborts the test.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(maps)
add_subdirectory(maps_io)
add_subdirectory(planners)
add_subdirectory(sim)
add_subdirectory(datasets)
add_subdirectory(eval)
add_subdirectory(cli)

if(SARBENCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SARBENCH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SARBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SARBENCH_INSTALL)
  include(SarbenchPackage)
endif()
