# One gtest binary per area; gtest_discover_tests registers every TEST with ctest.
function(pev_test name)
  cmake_parse_arguments(PT "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${PT_SOURCES})
  target_link_libraries(${name} PRIVATE ${PT_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "PEV_BIN_DIR=${CMAKE_BINARY_DIR}/bin;PEV_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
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
  pev_test(sim_tests SOURCES ${PEV_SIM_TESTS} LIBS pevsched_sim pevsched_centralised)
  add_dependencies(sim_tests pev-sim)
endif()

file(GLOB PEV_TRANSPORT_TESTS CONFIGURE_DEPENDS transport/*_test.cpp)
if(PEV_TRANSPORT_TESTS)
  pev_test(transport_tests SOURCES ${PEV_TRANSPORT_TESTS} LIBS pevsched_transport)
  add_dependencies(transport_tests pev-record)
  # Fallback when the binary is run by hand rather than by ctest (which sets PEV_BIN_DIR).
  target_compile_definitions(transport_tests PRIVATE PEV_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
endif()

# PEV model: data loading, tariffs, P(t), sessions, fleet config, horizon builder, pev-sim and
# pev-scenario on config/fleet.yaml.
file(GLOB PEV_PEV_TESTS CONFIGURE_DEPENDS pev/*_test.cpp)
if(PEV_PEV_TESTS)
  pev_test(pev_tests SOURCES ${PEV_PEV_TESTS} LIBS pevsched_pev pevsched_centralised nlohmann_json::nlohmann_json)
  add_dependencies(pev_tests pev-sim pev-scenario)
  # gtest_discover_tests keeps only the first ENVIRONMENT entry, so the sources and binaries
  # are also compiled in (the environment still wins when set).
  target_compile_definitions(pev_tests PRIVATE PEV_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             PEV_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
endif()

# The fleet's properties: real processes on the real udpm bus, started by tools/run_horizon.sh.
# Serial: two 42-process fleets at once on two cores would time each other out.
file(GLOB PEV_FLEET_TESTS CONFIGURE_DEPENDS fleet/*_test.cpp)
if(PEV_FLEET_TESTS)
  add_executable(fleet_tests ${PEV_FLEET_TESTS})
  target_link_libraries(fleet_tests PRIVATE pevsched_transport nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(fleet_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(fleet_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
  add_dependencies(fleet_tests pev-station pev-grid pev-benchmark pev-record pev-sim)
  target_compile_definitions(fleet_tests PRIVATE PEV_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}"
                             PEV_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(fleet_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES RUN_SERIAL TRUE TIMEOUT 600
                       ENVIRONMENT "PEV_BIN_DIR=${CMAKE_BINARY_DIR}/bin;PEV_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# pev-spy: the real binary run on logs written in the test.
file(GLOB PEV_SPY_TESTS CONFIGURE_DEPENDS spy/*_test.cpp)
if(PEV_SPY_TESTS)
  pev_test(spy_tests SOURCES ${PEV_SPY_TESTS} LIBS pevsched_spy pevsched_transport
           nlohmann_json::nlohmann_json)
  add_dependencies(spy_tests pev-spy)
  # Fallback when run by hand (gtest_discover_tests passes only PEV_BIN_DIR).
  target_compile_definitions(spy_tests PRIVATE PEV_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
endif()

# pev-gap on a real fleet horizon's log and damaged copies of it. Serial: it runs a fleet.
file(GLOB PEV_GAP_TESTS CONFIGURE_DEPENDS gap/*_test.cpp)
if(PEV_GAP_TESTS)
  add_executable(gap_tests ${PEV_GAP_TESTS})
  target_link_libraries(gap_tests PRIVATE pevsched_gap nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(gap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(gap_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
  add_dependencies(gap_tests pev-gap pev-station pev-grid pev-benchmark pev-record pev-sim)
  target_compile_definitions(gap_tests PRIVATE PEV_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}"
                             PEV_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(gap_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES RUN_SERIAL TRUE TIMEOUT 600
                       ENVIRONMENT "PEV_BIN_DIR=${CMAKE_BINARY_DIR}/bin;PEV_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()

# pev-logger as real processes on udpm, and recording a real fleet horizon (tools/run_horizon.sh).
# Serial: the fleet test runs a whole fleet; gtest_discover_tests sets properties per binary.
file(GLOB PEV_LOGGER_TESTS CONFIGURE_DEPENDS logger/*_test.cpp)
if(PEV_LOGGER_TESTS)
  add_executable(logger_tests ${PEV_LOGGER_TESTS})
  target_link_libraries(logger_tests PRIVATE pevsched_logger nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(logger_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set_target_properties(logger_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-bin)
  add_dependencies(logger_tests pev-logger pev-station pev-grid pev-benchmark pev-record)
  target_compile_definitions(logger_tests PRIVATE PEV_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}"
                             PEV_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(logger_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES RUN_SERIAL TRUE TIMEOUT 600
                       ENVIRONMENT "PEV_BIN_DIR=${CMAKE_BINARY_DIR}/bin;PEV_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endif()
