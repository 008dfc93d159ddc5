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
