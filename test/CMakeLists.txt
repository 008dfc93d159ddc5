# One gtest binary per area; gtest_discover_tests registers every TEST with ctest.
#   SERIAL: run alone (tests that start whole fleets would time each other out on two cores).
#   DEPENDS: binaries the tests run as processes.
# gtest_discover_tests passes only the first ENVIRONMENT entry on, so the source and binary
# directories are also compiled in (under both spellings the suites use); the environment
# still wins when set.
function(pev_test name)
  cmake_parse_arguments(PT "SERIAL" "" "SOURCES;LIBS;DEPENDS" ${ARGN})
  add_executable(${name} ${PT_SOURCES})
  target_link_libraries(${name} PRIVATE ${PT_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
  target_compile_definitions(${name} PRIVATE
                             PEV_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}" PEV_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin"
                             PEV_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" PEV_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  if(PT_DEPENDS)
    add_dependencies(${name} ${PT_DEPENDS})
  endif()
  set(props ENVIRONMENT "PEV_BIN_DIR=${CMAKE_BINARY_DIR}/bin")
  if(PT_SERIAL)
    # LABELS process: whole fleets of processes, which CI's sanitizer stage leaves out (README
    # "Fuzzing and sanitizers"; tools/run_sanitized_tests.sh --all runs them too). Under the
    # sanitizers every process of a fleet runs 2-3x slower: the backstop grows with the fleets'
    # own budgets (PEV_TEST_TIME_SCALE).
    list(APPEND props LABELS process)
    if(PEV_SANITIZE)
      list(APPEND props RUN_SERIAL TRUE TIMEOUT 1800)
    else()
      list(APPEND props RUN_SERIAL TRUE TIMEOUT 600)
    endif()
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

file(GLOB PEV_CORE_TESTS CONFIGURE_DEPENDS core/*_test.cpp)
if(PEV_CORE_TESTS)
  pev_test(core_tests SOURCES ${PEV_CORE_TESTS} LIBS pevsched_core)
endif()

file(GLOB PEV_CENTRALISED_TESTS CONFIGURE_DEPENDS centralised/*_test.cpp)
if(PEV_CENTRALISED_TESTS)
  pev_test(centralised_tests SOURCES ${PEV_CENTRALISED_TESTS} LIBS pevsched_centralised)
endif()

file(GLOB PEV_SIM_TESTS CONFIGURE_DEPENDS sim/*_test.cpp config/*_test.cpp)
if(PEV_SIM_TESTS)
  pev_test(sim_tests SOURCES ${PEV_SIM_TESTS} LIBS pevsched_sim pevsched_centralised DEPENDS pev-sim)
endif()

file(GLOB PEV_TRANSPORT_TESTS CONFIGURE_DEPENDS transport/*_test.cpp)
if(PEV_TRANSPORT_TESTS)
  pev_test(transport_tests SOURCES ${PEV_TRANSPORT_TESTS} LIBS pevsched_transport DEPENDS pev-logger)
endif()

# PEV model: data loading, tariffs, P(t), sessions, fleet config, horizon builder, pev-sim and
# pev-scenario on config/fleet.yaml.
file(GLOB PEV_PEV_TESTS CONFIGURE_DEPENDS pev/*_test.cpp)
if(PEV_PEV_TESTS)
  pev_test(pev_tests SOURCES ${PEV_PEV_TESTS} LIBS pevsched_pev pevsched_centralised nlohmann_json::nlohmann_json
           DEPENDS pev-sim pev-scenario pev-station pev-grid)
endif()

# The fleet's properties: real processes on the real udpm bus, started by tools/run_horizon.sh.
# Serial: two 42-process fleets at once on two cores would time each other out.
file(GLOB PEV_FLEET_TESTS CONFIGURE_DEPENDS fleet/*_test.cpp)
if(PEV_FLEET_TESTS)
  pev_test(fleet_tests SERIAL SOURCES ${PEV_FLEET_TESTS} LIBS pevsched_fleet pevsched_transport nlohmann_json::nlohmann_json
           DEPENDS pev-station pev-grid pev-benchmark pev-logger pev-sim)
endif()

# The same properties in one process: the grid's, the benchmark's and the stations' sessions on
# threads over an InProcessHub (src/transport/in_process_bus.hpp). Seconds, not minutes, and no
# multicast: not serial. (fleet/*_test.cpp above does not descend into fleet/in_process/.)
file(GLOB PEV_FLEET_INPROCESS_TESTS CONFIGURE_DEPENDS fleet/in_process/*_test.cpp)
if(PEV_FLEET_INPROCESS_TESTS)
  pev_test(fleet_inprocess_tests SOURCES ${PEV_FLEET_INPROCESS_TESTS} LIBS pevsched_fleet pevsched_centralised
           nlohmann_json::nlohmann_json)
endif()

# pev-spy: the real binary run on logs written in the test.
file(GLOB PEV_SPY_TESTS CONFIGURE_DEPENDS spy/*_test.cpp)
if(PEV_SPY_TESTS)
  pev_test(spy_tests SOURCES ${PEV_SPY_TESTS} LIBS pevsched_spy pevsched_transport
           nlohmann_json::nlohmann_json DEPENDS pev-spy)
endif()

# pev-gap on a real fleet horizon's log and damaged copies of it. Serial: it runs a fleet.
file(GLOB PEV_GAP_TESTS CONFIGURE_DEPENDS gap/*_test.cpp)
list(FILTER PEV_GAP_TESTS EXCLUDE REGEX "hostile_log_test")
if(PEV_GAP_TESTS)
  pev_test(gap_tests SERIAL SOURCES ${PEV_GAP_TESTS} LIBS pevsched_gap nlohmann_json::nlohmann_json
           DEPENDS pev-gap pev-station pev-grid pev-benchmark pev-logger pev-sim)
endif()

# pev-gap on hostile logs written in the test (no fleet, no udpm): not serial.
pev_test(gap_hostile_tests SOURCES gap/hostile_log_test.cpp LIBS pevsched_transport nlohmann_json::nlohmann_json
         DEPENDS pev-gap)

# pev-logger as real processes on udpm, and recording a real fleet horizon (tools/run_horizon.sh).
# Serial: the fleet test runs a whole fleet; gtest_discover_tests sets properties per binary.
file(GLOB PEV_LOGGER_TESTS CONFIGURE_DEPENDS logger/*_test.cpp)
if(PEV_LOGGER_TESTS)
  pev_test(logger_tests SERIAL SOURCES ${PEV_LOGGER_TESTS} LIBS pevsched_logger nlohmann_json::nlohmann_json
           DEPENDS pev-logger pev-station pev-grid pev-benchmark pev-gap)
endif()

# The day library (offline optimum, baselines, KPIs) in process on real data.
file(GLOB PEV_DAY_TESTS CONFIGURE_DEPENDS day/*_test.cpp)
list(FILTER PEV_DAY_TESTS EXCLUDE REGEX "run_day_test")
if(PEV_DAY_TESTS)
  pev_test(day_tests SOURCES ${PEV_DAY_TESTS} LIBS pevsched_day pevsched_sim)
endif()

# A short day through the real shell-started fleet (tools/run_day.sh), killed and restarted.
# Serial: it runs fleets.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/day/run_day_test.cpp)
  pev_test(run_day_tests SERIAL SOURCES day/run_day_test.cpp LIBS nlohmann_json::nlohmann_json pevsched_transport
           DEPENDS pev-day pev-day-progress pev-station pev-grid pev-benchmark pev-logger pev-scenario)
endif()

# Every msgs/*.lcm field name is usable in every language lcm-gen targets.
add_test(NAME MsgFieldNames.NoKeywordOfAnyLcmLanguage
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/msgs/field_names_test.py ${PROJECT_SOURCE_DIR}/msgs)

# README.md's test-port table names every udpm port a test opens, and no stale row.
add_test(NAME ReadmeTestPorts.EveryOpenedPortIsInTheTable
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme/test_ports_test.py ${PROJECT_SOURCE_DIR})

# Progress lines of the main job on a pipe: run_day.sh per horizon, pev-sim per run. Serial: a
# short day of fleets.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/progress/progress_lines_test.cpp)
  pev_test(progress_tests SERIAL SOURCES progress/progress_lines_test.cpp LIBS nlohmann_json::nlohmann_json
           DEPENDS pev-day pev-day-progress pev-station pev-grid pev-benchmark pev-logger pev-sim)
endif()
