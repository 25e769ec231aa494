sarbench_library(eval
  SOURCES
    src/provenance.cpp
    src/queries.cpp
    src/benchmark.cpp
    src/pipeline.cpp
    src/stats.cpp
    src/suite.cpp
    src/sweep.cpp
    src/report.cpp
    src/export.cpp
    src/gate.cpp
    src/figures.cpp
    src/replay.cpp
    src/verify.cpp
    src/bidir_analysis.cpp
    ${PROJECT_BINARY_DIR}/generated/version_info.cpp
  PUBLIC_DEPS sarbench::core sarbench::maps sarbench::maps_io sarbench::planners sarbench::sim nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb SQLite::SQLite3)
add_dependencies(sarbench_eval sarbench_version_info)
set_source_files_properties(${PROJECT_BINARY_DIR}/generated/version_info.cpp PROPERTIES GENERATED TRUE)
