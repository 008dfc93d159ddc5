#pragma once
// pev-station's whole horizon on a Bus it is given (docs/fleet.md "Fleet (one horizon over LCM)"): answer the grid's
// announcements with its problem until the horizon starts, negotiate (NegotiationAgent),
// repeat its allocation until the plan arrives, apply slot k (the committed plan, or the plan in
// force as fallback) to its state file and write OUT/station_<i>.json. The binary parses its
// command line and opens the bus; tests run the same session on an InProcessBus.
#include <string>

#include <nlohmann/json.hpp>

#include "fleet/fleet_process.hpp"
#include "fleet/negotiation_agent.hpp"
#include "transport/bus.hpp"

namespace pevsched {

struct StationSessionOptions {
  int station = 0;                   // 0..n-1 (checked by the caller)
  std::string out_dir;               // station_<i>.json; empty: not written
  std::string state_dir = "state";   // station_<i>.json, the MPC state
};

struct StationReport : SessionReport {
  bool negotiated = false;        // false: it never took part (kNoHorizon, kBadInput)
  NegotiationResult negotiation;  // its own result, as published in its allocation
};

// Throws what the state and file writes throw (ConfigError on a corrupt state file: bad input).
StationReport RunStationSession(FleetProcess fp, Bus& bus, const StationSessionOptions& options);

}  // namespace pevsched
