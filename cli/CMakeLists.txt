add_executable(sarbench main.cpp common.cpp world.cpp planners.cpp plan.cpp bench.cpp report.cpp gate.cpp detect_eval.cpp)
target_link_libraries(sarbench PRIVATE sarbench::maps sarbench::planners sarbench::eval sarbench::datasets CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
sarbench_set_warnings(sarbench)
sarbench_link_ompl_first(sarbench)
