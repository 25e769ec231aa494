add_executable(sarbench main.cpp common.cpp world.cpp planners.cpp plan.cpp bench.cpp report.cpp gate.cpp plot.cpp mission.cpp replay.cpp verify.cpp detect_eval.cpp detect.cpp dataset.cpp analyze.cpp)
target_link_libraries(sarbench PRIVATE sarbench::maps sarbench::maps_io sarbench::planners sarbench::eval sarbench::datasets CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
sarbench_set_warnings(sarbench)
sarbench_link_ompl_first(sarbench)

# The plotting script ships beside the executable: BUILD/share/sarbench/ here, PREFIX/share/sarbench/ when
# installed (cli/plot.cpp looks in both, relative to the running executable).
configure_file(${PROJECT_SOURCE_DIR}/results/plots/sarbench_plots.py
               ${PROJECT_BINARY_DIR}/share/sarbench/sarbench_plots.py COPYONLY)
if(SARBENCH_INSTALL)
  install(TARGETS sarbench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
  install(FILES ${PROJECT_SOURCE_DIR}/results/plots/sarbench_plots.py
          DESTINATION ${CMAKE_INSTALL_DATADIR}/sarbench COMPONENT runtime)
endif()
