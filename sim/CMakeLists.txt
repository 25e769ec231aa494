# The closed-loop mission simulator: the vehicle's sensor and map, its compute latency, its tracking of the
# trajectory and the replanning loop. It uses the planners; evaluation (eval/) uses it.
sarbench_library(sim
  SOURCES
    src/vehicle_map.cpp
    src/clearance.cpp
    src/sensor.cpp
    src/latency.cpp
    src/tracking.cpp
    src/mission.cpp
    src/mission_options.cpp
  PUBLIC_DEPS sarbench::core sarbench::maps sarbench::planners nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)
