#pragma once
// The fleet config (config/fleet.yaml): one fleet, its stations, grid, data, sessions and the
// negotiation's network, noise, dynamics and termination. Read with the strict ConfigNode:
// unknown keys are errors and every error names the file, the line and the key.
// docs/config.md "config/fleet.yaml keys" lists every key.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "config/config_node.hpp"
#include "config/sim_config.hpp"
#include "core/dynamics/dynamics_options.hpp"
#include "core/graph/edge_schedule.hpp"
#include "core/graph/generators.hpp"
#include "core/noise/noise_model.hpp"
#include "core/problem/agent_cost.hpp"
#include "core/termination/termination.hpp"
#include "charging/forecast/arrival_forecast.hpp"
#include "charging/model/fleet_types.hpp"
#include "charging/scenario/grid_power.hpp"
#include "charging/data/pev_data.hpp"
#include "charging/model/scenario_clock.hpp"
#include "charging/scenario/session_sampler.hpp"
#include "grid_signal/signal_options.hpp"

namespace pevsched {

struct LcmOptions {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  std::string channel_prefix = "PEV_";
  // Each agent publishes its gradients and fluxes on its own udpm group (ports after the URL's),
  // which only its neighbours, the grid and recorders join (src/fleet/fleet_groups.hpp).
  bool agent_groups = true;
};

// security: (docs/security.md "Security"). With auth required, every fleet message carries
// pairwise tags or the grid's signature, under the keys of each party's own file in key_dir
// (src/transport/auth_bus.hpp).
struct SecurityOptions {
  bool auth_required = true;  // auth: required | off
  std::string key_dir;        // grid.key and station_I.key; empty: <state dir>/keys
  double max_clock_skew_s = 2.0;  // how far clocks may disagree when a station adopts the grid's run
};

// What a horizon knows of the sessions (docs/design.md §3.7).
enum class ArrivalInfo {
  kPluggedIn,  // the EVs plugged in at k, with their declared departure and energy
  kKnown,      // every session that overlaps the horizon (reservations)
  kForecast,   // plugged_in, hedged by the forecast of the EVs still to come (forecast/arrival_forecast.hpp)
};
const char* ToString(ArrivalInfo info);

// chargers: where a station's sessions come from (docs/ocpp.md "The station's side"). With
// `ocpp`, each station's pev-charger state file in the station's state directory, not the
// scenario CSV; the OCPP clock of absolute slot k is start_utc + k * slot_seconds (900 in real
// time, fewer on a compressed scenario clock).
struct ChargerSource {
  bool ocpp = false;       // source: file | ocpp
  int slot_seconds = 900;  // OCPP seconds per 15-min slot
  int stale_after_s = 150; // a counters file older than this: the endpoint is down, the charger offline
  // The meter register's resolution (Wh): within it the meter cannot tell its reading from the
  // station's record of what the charger took (fleet/ocpp_sessions.hpp DeliveredKwh).
  double meter_resolution_wh = 1.0;
  // Trust after verification: a charger not yet seen holding a limit (charger_<i>.json
  // `verified`) has its full power reserved, and nothing planned, while it has an open
  // transaction; the zero profile that follows is its test. Off by default: on a site whose
  // chargers are all new it costs most of the evening's completion (measured), so it is for
  // commissioning and for sites that have run it once. docs/ocpp.md "Faults keep the feeder safe".
  bool reserve_unverified = false;
};

struct FleetConfig {
  // fleet:
  int64_t fleet_id = 1;
  int stations = 40;              // n; agent n is the grid agent
  int64_t horizon = 0;            // the default k (first slot of the horizon)
  int slots = 96;                 // T, 15-min slots
  ScenarioClock clock;            // fleet.start: local time of absolute slot 0
  uint64_t seed = 1;              // master seed: graph, noise and sampling seeds derive from it
  std::string sessions_file;      // resolved path; empty = sample from `sessions:` on load
  bool warm_start = true;         // start horizon k from the last committed plan, shifted
  int64_t warm_max_iterations = 0;  // iteration budget of a warm-started horizon; 0: termination's
  ArrivalInfo arrivals = ArrivalInfo::kPluggedIn;
  ForecastHedge forecast;         // fleet.forecast_reserve_share, forecast_congestion_eur_per_kwh
  bool fill_start = true;         // a session no plan covers starts at its filling power
  // A horizon in which no station takes part in any slot runs one iteration (its plan is x = 0).
  bool idle_stop = true;
  int64_t arrival_max_iterations = 0;  // warm-started budget when an EV arrived since the plan; 0: warm's
  // data:
  DataFiles data;                 // data.dir resolved against the config file's directory
  // station: (a number or a list cycled over the stations)
  std::vector<StationSpec> station_specs;  // one per station
  Penalty station_penalty{PenaltyKind::kSquaredHinge, 10.0};
  // grid:
  GridAgentCost grid;             // mode, quadratic (κ or ε), sigma_g
  GridSupplyOptions supply;       // transformer_kw, households
  SignalSource signals = SignalSource::kFile;  // grid.signals: file | openadr3
  OpenAdrOptions openadr;         // openadr: (read with grid.signals: openadr3)
  // sessions: (pev-scenario's sampler)
  SessionSamplingOptions sampling;
  // network: (graph among the stations; the grid agent is a hub linked to each)
  GraphOptions graph;
  EdgeScheduleOptions schedule;
  double hub_weight = 1.0;
  NoiseOptions noise;
  DynamicsOptions dynamics;       // dynamics: one run's keys
  std::string dynamics_label;     // "<dynamics>/<mode>" unless dynamics.label
  TerminationOptions termination;
  // pev-sim only: runs (each defaults to `dynamics:`), output, ipopt.
  std::vector<RunSpec> runs;
  OutputOptions output;
  double ipopt_tolerance = 1e-10;
  LcmOptions lcm;
  SecurityOptions security;
  ChargerSource chargers;
  // Where it came from.
  std::string config_file;
  uint64_t config_hash = 0;       // FNV-1a 64 of the file's bytes (before --set overrides)

  bool IsValid(std::string* error) const;
};

// FNV-1a, 64 bit: a stable hash so processes can tell they run different configs.
uint64_t Fnv1a64(std::string_view bytes);

// Reads FILE, hashes its bytes, applies `key.path=value` overrides and reads the fleet config.
// Throws ConfigError.
FleetConfig LoadFleetConfig(const std::string& file, const std::vector<std::string>& overrides);
// The same from an already parsed root (pev-sim); `file` is read again for the hash, and
// relative paths resolve against its directory.
FleetConfig ReadFleetConfig(const ConfigNode& root, const std::string& file);

// The openadr: section (pev/config/openadr_config.cpp). Throws ConfigError.
void ReadOpenAdrSection(const ConfigNode& n, OpenAdrOptions* o);
// The chargers: section (charging/config/chargers_config.cpp), read after fleet:, whose
// arrivals it constrains. Throws ConfigError.
void ReadChargersSection(const ConfigNode& n, FleetConfig* c);

// Everything a horizon is built from.
struct FleetInputs {
  FleetConfig config;
  FleetData data;
  std::vector<Session> sessions;
};

// Loads config/data and the sessions file (or samples sessions when fleet.sessions_file is
// empty) and checks they fit the config. Throws ConfigError.
FleetInputs LoadFleetInputs(const FleetConfig& config);

}  // namespace pevsched
