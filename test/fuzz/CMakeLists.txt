# libFuzzer harnesses (docs/testing.md "Fuzzing and sanitizers"), built with -DPEV_FUZZ=ON and clang.
# Adding a harness is one pev_fuzzer() line: its sources, libraries and seed directories.
# Seeds: test/fuzz/corpus/<harness>/ (committed: small real files and every crash reproducer,
# so each is a regression test), files copied from config/ at configure time, and encoded
# example messages and logs written at build time by fuzz_make_seeds.
# ctest's short runs: all harnesses together take about a minute on a quiet 2-core machine.
# The harnesses that parse text or write each input to a file run about 10x slower than the
# message decoders, so they get a twentieth (RUNS_SCALE 20). At 20000 and a tenth, all 16 took
# 236 s on this machine under a load of 15 (three other builds), hence these numbers.
set(PEV_FUZZ_RUNS 10000 CACHE STRING "executions per message harness when ctest runs it")
set(PEV_FUZZ_SEEDS ${CMAKE_BINARY_DIR}/fuzz-seeds)
add_custom_target(fuzz_all)

# Real messages and logs as seeds (transport/messages.hpp's examples, a coherent horizon).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE pevsched_protocol pevsched_charging)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR}/test)
add_custom_command(OUTPUT ${PEV_FUZZ_SEEDS}/.made
                   COMMAND fuzz_make_seeds ${PEV_FUZZ_SEEDS}
                   COMMAND ${CMAKE_COMMAND} -E touch ${PEV_FUZZ_SEEDS}/.made
                   DEPENDS fuzz_make_seeds COMMENT "fuzz seeds: encoded messages and logs")
add_custom_target(fuzz_seeds DEPENDS ${PEV_FUZZ_SEEDS}/.made)

# Seed files from the source tree, copied into a directory of their own (libFuzzer reads
# corpus directories recursively, so config/ itself would drag config/data along).
function(pev_fuzz_copy_seeds dir)
  file(MAKE_DIRECTORY ${PEV_FUZZ_SEEDS}/${dir})
  foreach(f ${ARGN})
    file(COPY ${f} DESTINATION ${PEV_FUZZ_SEEDS}/${dir})
  endforeach()
endfunction()

function(pev_fuzzer name)
  cmake_parse_arguments(F "" "RUNS_SCALE" "SOURCES;LIBS;DEFINES;SEEDS" ${ARGN})
  set(runs ${PEV_FUZZ_RUNS})
  if(F_RUNS_SCALE)
    math(EXPR runs "${PEV_FUZZ_RUNS} / ${F_RUNS_SCALE}")
  endif()
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_definitions(${name} PRIVATE ${F_DEFINES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-bin)
  add_dependencies(${name} fuzz_seeds)
  add_dependencies(fuzz_all ${name})
  set(dirs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  foreach(d ${F_SEEDS})
    list(APPEND dirs ${PEV_FUZZ_SEEDS}/${d})
  endforeach()
  # tools/fuzz.sh runs these same commands (ctest --show-only=json-v1) with more runs.
  # run_fuzzer.sh: new inputs go to a scratch corpus in the build tree, never into the seeds.
  add_test(NAME Fuzz.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${name}> ${runs}
                   ${CMAKE_BINARY_DIR}/fuzz-work/${name} ${dirs})
  set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 600)
endfunction()

pev_fuzz_copy_seeds(config ${PROJECT_SOURCE_DIR}/config/fleet.yaml ${PROJECT_SOURCE_DIR}/config/paper_fig1.yaml
                    ${PROJECT_SOURCE_DIR}/config/paper_fig2.yaml ${PROJECT_SOURCE_DIR}/config/paper_tuned.yaml)
# Scenario files pev-scenario wrote (config/data/SOURCES.md).
pev_fuzz_copy_seeds(scenario ${PROJECT_SOURCE_DIR}/config/data/default_sessions.csv
                    ${PROJECT_SOURCE_DIR}/config/data/weekend_sessions.csv ${PROJECT_SOURCE_DIR}/config/data/workplace_sessions.csv)
file(GLOB PEV_DATA_CSVS ${PROJECT_SOURCE_DIR}/config/data/*.csv)
list(FILTER PEV_DATA_CSVS EXCLUDE REGEX "residential_loads")  # 600 KB: too big a seed
pev_fuzz_copy_seeds(data_csv ${PEV_DATA_CSVS})
file(GLOB PEV_LCM_SEEDS ${PROJECT_SOURCE_DIR}/msgs/*.lcm ${PROJECT_SOURCE_DIR}/test/spy/types/*.lcm)
pev_fuzz_copy_seeds(lcm_types ${PEV_LCM_SEEDS})

foreach(type header_t horizon_t agent_problem_t gradient_t flux_t allocation_t plan_t benchmark_t)
  pev_fuzzer(fuzz_decode_${type} SOURCES fuzz_message.cpp LIBS pevsched_protocol
             DEFINES PEV_FUZZ_TYPE=${type} SEEDS messages/${type})
endforeach()
pev_fuzzer(fuzz_auth SOURCES fuzz_auth.cpp LIBS pevsched_protocol SEEDS messages/gradient_t)
pev_fuzzer(fuzz_inbox RUNS_SCALE 20 SOURCES fuzz_inbox.cpp LIBS pevsched_fleet SEEDS messages/inbox)
pev_fuzzer(fuzz_event_log RUNS_SCALE 20 SOURCES fuzz_event_log.cpp LIBS pevsched_protocol SEEDS logs)
pev_fuzzer(fuzz_gap_log RUNS_SCALE 20 SOURCES fuzz_gap_log.cpp LIBS pevsched_gap SEEDS logs)
pev_fuzzer(fuzz_spy_log RUNS_SCALE 20 SOURCES fuzz_spy_log.cpp LIBS pevsched_spy SEEDS logs)
pev_fuzzer(fuzz_lcm_types SOURCES fuzz_lcm_types.cpp LIBS pevsched_spy SEEDS lcm_types)
pev_fuzzer(fuzz_config RUNS_SCALE 20 SOURCES fuzz_config.cpp LIBS pevsched_sim pevsched_charging
           DEFINES PEV_FUZZ_FLEET_CONFIG="${PROJECT_SOURCE_DIR}/config/fleet.yaml" SEEDS config)
pev_fuzzer(fuzz_scenario_csv RUNS_SCALE 20 SOURCES fuzz_scenario_csv.cpp LIBS pevsched_charging SEEDS scenario)
pev_fuzzer(fuzz_data_csv RUNS_SCALE 20 SOURCES fuzz_data_csv.cpp LIBS pevsched_charging SEEDS data_csv)
pev_fuzzer(fuzz_state_json RUNS_SCALE 20 SOURCES fuzz_state_json.cpp LIBS pevsched_charging SEEDS state)
# OCPP-J frames (src/ocpp): both versions on every input; seeds are the specs' examples and
# malformed frames (test/fuzz/corpus/fuzz_ocpp_frame/).
pev_fuzzer(fuzz_ocpp_frame SOURCES fuzz_ocpp_frame.cpp LIBS pevsched_ocpp)
# OpenADR 3 events (src/grid_signal): the event reader and the expansion onto slots; seeds are
# hand-written events, good and bad (test/fuzz/corpus/fuzz_openadr_events/).
pev_fuzzer(fuzz_openadr_events SOURCES fuzz_openadr_events.cpp LIBS pevsched_grid_signal)
