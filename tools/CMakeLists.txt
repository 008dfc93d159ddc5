if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pev-sim/main.cpp)
  add_executable(pev-sim pev-sim/main.cpp)
  file(READ ${CMAKE_SOURCE_DIR}/config/paper_fig1.yaml PEV_DEFAULT_CONFIG_TEXT)
  configure_file(pev-sim/embedded_default_config.hpp.in
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_default_config.hpp @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/config/paper_fig1.yaml)
  target_include_directories(pev-sim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  # pevsched_day: --day records STATE/day.json (day/day_progress.hpp) for pev-day.
  target_link_libraries(pev-sim PRIVATE pevsched_sim pevsched_day CLI11::CLI11)
  target_compile_definitions(pev-sim PRIVATE PEV_PLOT_PYTHON="${PEV_PLOT_PYTHON}"
                             PEV_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plots/plot_sim.py")
endif()

# Google Benchmark binaries: built, never run by ctest.
file(GLOB PEV_BENCHES CONFIGURE_DEPENDS bench/*_bench.cpp)
foreach(src ${PEV_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE pevsched_core pevsched_centralised benchmark::benchmark)
endforeach()
if(TARGET auth_bench)
  target_link_libraries(auth_bench PRIVATE pevsched_protocol)
endif()

# pev-keygen: writes the fleet secret for authenticated messages (docs/security.md "Security").
add_executable(pev-keygen pev-keygen/main.cpp)
target_link_libraries(pev-keygen PRIVATE pevsched_transport CLI11::CLI11)

# pev-scenario: samples sessions from config/data into a scenario CSV.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/pev-scenario/main.cpp)
  add_executable(pev-scenario pev-scenario/main.cpp)
  target_link_libraries(pev-scenario PRIVATE pevsched_charging pevsched_io CLI11::CLI11)
endif()

# pev-spy: lcm-spy style inspector of our event logs and the live bus, see docs/logging.md "pev-spy".
add_executable(pev-spy pev-spy/main.cpp)
target_link_libraries(pev-spy PRIVATE pevsched_spy pevsched_protocol CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)

# pev-gap: optimality-gap analysis of a recorded fleet log (docs/gap.md "pev-gap").
add_executable(pev-gap pev-gap/main.cpp)
target_link_libraries(pev-gap PRIVATE pevsched_gap CLI11::CLI11)
target_compile_definitions(pev-gap PRIVATE PEV_PLOT_PYTHON="${PEV_PLOT_PYTHON}"
                           PEV_GAP_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plots/plot_gap.py")

# spy_make_log: synthetic large log for tools/bench/spy_bench.sh.
add_executable(spy_make_log bench/make_log.cpp)
target_link_libraries(spy_make_log PRIVATE pevsched_protocol)

# pev-logger: the one recorder, with lcm-logger's flags (filters, splits, lean logs, run summary
# with sequence gaps), docs/logging.md "pev-logger"; publish_flood feeds it in tools/bench/logger_bench.sh.
add_executable(pev-logger pev-logger/main.cpp)
target_link_libraries(pev-logger PRIVATE pevsched_logger pevsched_fleet Threads::Threads)
add_executable(publish_flood bench/publish_flood.cpp)
target_link_libraries(publish_flood PRIVATE pevsched_protocol CLI11::CLI11)

# pev-day: the KPIs of a day run by tools/run_day.sh, with the offline optimum and baselines
# (docs/day.md "A day of charging").
add_executable(pev-day pev-day/main.cpp)
target_link_libraries(pev-day PRIVATE pevsched_day CLI11::CLI11)
target_compile_definitions(pev-day PRIVATE PEV_PLOT_PYTHON="${PEV_PLOT_PYTHON}"
                           PEV_DAY_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plots/plot_day.py")

# pev-day-progress: run_day.sh's day.json, read and written in C++ (src/day/day_progress.hpp).
add_executable(pev-day-progress pev-day-progress/main.cpp)
target_link_libraries(pev-day-progress PRIVATE pevsched_day CLI11::CLI11)

# pev-intruder: forges and replays on a fleet's groups without the key (src/fleet/intruder.hpp),
# all day long for tools/chaos_day.py (docs/day.md "Chaos day").
add_executable(pev-intruder pev-intruder/main.cpp)
target_link_libraries(pev-intruder PRIVATE pevsched_fleet CLI11::CLI11 nlohmann_json::nlohmann_json)
