# The fleet's processes: one binary per service, into build/bin.
foreach(service station grid benchmark)
  add_executable(pev-${service} ${service}/main.cpp)
  target_link_libraries(pev-${service} PRIVATE pevsched_fleet CLI11::CLI11)
endforeach()
target_link_libraries(pev-benchmark PRIVATE pevsched_centralised)

# The grid-signal client beside pev-grid (docs/openadr.md "The signal path").
add_executable(pev-signals signals/main.cpp)
target_link_libraries(pev-signals PRIVATE pevsched_openadr pevsched_pev CLI11::CLI11)
