# Maths library: no LCM, no files, no clock.
file(GLOB_RECURSE PEV_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(pevsched_core STATIC ${PEV_CORE_SOURCES})
target_include_directories(pevsched_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_core PUBLIC Eigen3::Eigen)

# Centralised benchmark: the same problem as a QP, solved by Ipopt.
file(GLOB_RECURSE PEV_CENTRALISED_SOURCES CONFIGURE_DEPENDS centralised/*.cpp)
add_library(pevsched_centralised STATIC ${PEV_CENTRALISED_SOURCES})
target_link_libraries(pevsched_centralised PUBLIC pevsched_core PRIVATE ipopt_system)

# Config: YAML to options structs, with file/line/key errors.
file(GLOB_RECURSE PEV_CONFIG_SOURCES CONFIGURE_DEPENDS config/*.cpp)
add_library(pevsched_config STATIC ${PEV_CONFIG_SOURCES})
target_link_libraries(pevsched_config PUBLIC pevsched_core yaml-cpp fmt::fmt nlohmann_json::nlohmann_json)

# Files written atomically (temp file, fsync, rename) and staged output directories.
add_library(pevsched_io STATIC io/output_dir.cpp)
target_include_directories(pevsched_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_io PUBLIC fmt::fmt)

# Simulator: experiments in one process, with their outputs.
file(GLOB_RECURSE PEV_SIM_SOURCES CONFIGURE_DEPENDS sim/*.cpp)
add_library(pevsched_sim STATIC ${PEV_SIM_SOURCES})
target_link_libraries(pevsched_sim PUBLIC pevsched_core pevsched_centralised pevsched_config pevsched_io
                      nlohmann_json::nlohmann_json fmt::fmt spdlog::spdlog)

# The grid signal (docs/openadr.md): OpenADR 3 events to per-slot caps and prices, pure (no
# network, files or clock).
file(GLOB PEV_GRID_SIGNAL_SOURCES CONFIGURE_DEPENDS grid_signal/*.cpp)
add_library(pevsched_grid_signal STATIC ${PEV_GRID_SIGNAL_SOURCES})
target_include_directories(pevsched_grid_signal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_grid_signal PUBLIC nlohmann_json::nlohmann_json fmt::fmt)

# The signal file between pev-signals and the horizons (docs/openadr.md "The signal path").
add_library(pevsched_signal_file STATIC signal_file/signal_file.cpp)
target_link_libraries(pevsched_signal_file PUBLIC pevsched_grid_signal pevsched_config pevsched_io)

# The charging model (the PEVs, stations, tariffs and feeder), floor by floor: model/ (the plain
# types: sessions, stations, plan rows, FleetData, the scenario clock), data/ (the strict CSV
# reader and the loaders of config/data), scenario/ (tariffs, P(t), the session sampler and
# file), state/ (the charger model, station state files), forecast/ (the demand still to
# arrive), config/ (the fleet config), horizon/ (FleetHorizon and its builder, the top). A floor includes only floors below it.
file(GLOB_RECURSE PEV_CHARGING_SOURCES CONFIGURE_DEPENDS charging/*.cpp)
add_library(pevsched_charging STATIC ${PEV_CHARGING_SOURCES})
target_link_libraries(pevsched_charging PUBLIC pevsched_core pevsched_config pevsched_io pevsched_signal_file pevsched_ocpp nlohmann_json::nlohmann_json
                      yaml-cpp fmt::fmt)
# pev-sim runs fleet horizons (sim/fleet_sim_config.cpp).
target_link_libraries(pevsched_sim PUBLIC pevsched_charging)

# Transport, type-agnostic: the Bus over LCM (udpm/memq), over LCM event logs and in process,
# and authentication as a Bus layer (AuthBus, the fleet key). It knows no message type.
file(GLOB PEV_TRANSPORT_SOURCES CONFIGURE_DEPENDS transport/*.cpp)
add_library(pevsched_transport STATIC ${PEV_TRANSPORT_SOURCES})
target_include_directories(pevsched_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_transport PUBLIC lcm_system PRIVATE PkgConfig::SODIUM)

# The fleet protocol: channel names, the per-type checks and layout, the typed codec (Screen),
# lean messages' active slots, agent problems as messages, horizon_t's signal record (by
# grid_signal's names). Above transport, core and grid_signal.
file(GLOB PEV_PROTOCOL_SOURCES CONFIGURE_DEPENDS protocol/*.cpp)
add_library(pevsched_protocol STATIC ${PEV_PROTOCOL_SOURCES})
target_link_libraries(pevsched_protocol PUBLIC pevsched_transport pevsched_core pevsched_grid_signal pev_msgs)

# The fleet: one agent's side of the negotiation over a Bus, the plan, states, services' common
# start-up, and each service's whole horizon as a session on a Bus (grid, station, benchmark:
# the last one solves with Ipopt). Above the maths library, the PEV model and the transport.
file(GLOB PEV_FLEET_SOURCES CONFIGURE_DEPENDS fleet/*.cpp)
add_library(pevsched_fleet STATIC ${PEV_FLEET_SOURCES})
target_link_libraries(pevsched_fleet PUBLIC pevsched_core pevsched_charging pevsched_protocol pevsched_transport pevsched_io pevsched_charger_files
                      pevsched_centralised nlohmann_json::nlohmann_json fmt::fmt)

# pev-spy's library: the lcm-spy table and JSON decoding of our types (docs/logging.md "pev-spy").
file(GLOB PEV_SPY_SOURCES CONFIGURE_DEPENDS spy/*.cpp)
add_library(pevsched_spy STATIC ${PEV_SPY_SOURCES})
target_link_libraries(pevsched_spy PUBLIC pevsched_protocol nlohmann_json::nlohmann_json fmt::fmt)

# pev-gap's library: optimality-gap analysis of a recorded fleet log (docs/gap.md "pev-gap").
file(GLOB PEV_GAP_SOURCES CONFIGURE_DEPENDS gap/*.cpp)
add_library(pevsched_gap STATIC ${PEV_GAP_SOURCES})
target_link_libraries(pevsched_gap PUBLIC pevsched_fleet pevsched_protocol pevsched_io
                      nlohmann_json::nlohmann_json fmt::fmt)

# pev-logger's library: rotated event logs, the receive/writer queue, the run summary with
# sequence gaps (docs/logging.md "pev-logger").
file(GLOB PEV_LOGGER_SOURCES CONFIGURE_DEPENDS logger/*.cpp)
add_library(pevsched_logger STATIC ${PEV_LOGGER_SOURCES})
target_link_libraries(pevsched_logger PUBLIC pevsched_protocol nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11)

# A day of receding-horizon charging: the fleet's day from its state files, the whole-day
# problem (offline optimum), the baselines and the KPIs (docs/day.md "A day of charging").
file(GLOB PEV_DAY_SOURCES CONFIGURE_DEPENDS day/*.cpp)
add_library(pevsched_day STATIC ${PEV_DAY_SOURCES})
target_link_libraries(pevsched_day PUBLIC pevsched_fleet pevsched_charging pevsched_centralised pevsched_io
                      nlohmann_json::nlohmann_json fmt::fmt)

# OCPP-J framing, the charger link's first layer: frames to typed messages and back, the
# CALLERROR each malformed frame gets per version (docs/ocpp.md), and what a charger takes of a
# limit (charging_limit: the charging model's actuator calls it too). No networking, files or clock.
file(GLOB PEV_OCPP_SOURCES CONFIGURE_DEPENDS ocpp/*.cpp)
add_library(pevsched_ocpp STATIC ${PEV_OCPP_SOURCES})
target_include_directories(pevsched_ocpp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_ocpp PUBLIC nlohmann_json::nlohmann_json)

# pev-charger's library: the OCPP central system for one station's charger: config, the
# per-connection protocol (link, handlers), profiles from commits, the state file, and the
# Beast/Asio endpoint with TLS (docs/ocpp.md "pev-charger").
# Not in the fuzz build: no harness uses it (the frame parser's is fuzz_ocpp_frame).
# Its files, apart (no Asio, so in every build): the state, commit and declaration files and UTC
# times, which pev-station reads and writes too (fleet/ocpp_sessions.hpp).
set(PEV_CHARGER_FILE_SOURCES charger/charger_state.cpp charger/commit_file.cpp charger/declaration.cpp
    charger/utc_time.cpp)
add_library(pevsched_charger_files STATIC ${PEV_CHARGER_FILE_SOURCES})
target_include_directories(pevsched_charger_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pevsched_charger_files PUBLIC pevsched_config pevsched_io nlohmann_json::nlohmann_json fmt::fmt)
if(NOT PEV_FUZZ)
  file(GLOB PEV_CHARGER_SOURCES CONFIGURE_DEPENDS charger/*.cpp)
  list(TRANSFORM PEV_CHARGER_FILE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE PEV_CHARGER_FILE_PATHS)
  list(REMOVE_ITEM PEV_CHARGER_SOURCES ${PEV_CHARGER_FILE_PATHS})
  add_library(pevsched_charger STATIC ${PEV_CHARGER_SOURCES})
  target_link_libraries(pevsched_charger PUBLIC pevsched_charger_files pevsched_ocpp pevsched_config pevsched_io Boost::boost
                        OpenSSL::SSL OpenSSL::Crypto Threads::Threads nlohmann_json::nlohmann_json fmt::fmt)
endif()

# The OpenADR 3 client (docs/openadr.md "The signal path"): HTTP(S) on Boost.Beast with a hard
# deadline, OAuth2 client credentials, paged /events, /reports; and pev-signals' signal file.
# Not in the fuzz build: no harness uses it (the events parser's is fuzz_openadr_events, on
# pevsched_grid_signal), and its Asio coroutines need C++20 <coroutine>, which clang 14 with
# libstdc++ 12 lacks.
if(NOT PEV_FUZZ)
  file(GLOB PEV_OPENADR_SOURCES CONFIGURE_DEPENDS openadr/*.cpp)
  add_library(pevsched_openadr STATIC ${PEV_OPENADR_SOURCES})
  target_include_directories(pevsched_openadr PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(pevsched_openadr PUBLIC pevsched_grid_signal pevsched_io nlohmann_json::nlohmann_json
                        fmt::fmt OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
endif()
