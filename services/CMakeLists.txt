# The fleet's processes: one binary per service, into build/bin.
foreach(service station grid benchmark)
  add_executable(pev-${service} ${service}/main.cpp)
  target_link_libraries(pev-${service} PRIVATE pevsched_fleet CLI11::CLI11)
endforeach()
target_link_libraries(pev-benchmark PRIVATE pevsched_centralised)
# pev-charger: the long-running OCPP endpoint beside the per-horizon pev-station.
add_executable(pev-charger charger/main.cpp)
target_link_libraries(pev-charger PRIVATE pevsched_charger CLI11::CLI11)
# pev-declare: a session's departure and energy for pev-charger (docs/ocpp.md "Declarations").
add_executable(pev-declare charger/declare_main.cpp)
target_link_libraries(pev-declare PRIVATE pevsched_charger CLI11::CLI11)

# The grid-signal client beside pev-grid (docs/openadr.md "The signal path").
add_executable(pev-signals signals/main.cpp)
target_link_libraries(pev-signals PRIVATE pevsched_openadr pevsched_charging CLI11::CLI11)
