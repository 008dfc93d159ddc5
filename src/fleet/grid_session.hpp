#pragma once
// pev-grid's whole horizon on a Bus it is given (docs/fleet.md "Fleet (one horizon over LCM)"), as the phases of
// fleet/grid_phases.hpp: AnnounceHorizon until every station has answered, Negotiate as the grid
// agent (NegotiationAgent), CollectAllocations (telling stragglers that negotiation is over with
// a PENDING plan) and build the plan (BuildPlan), CommitPlan (publish it, answer late
// allocations, wait for pev-benchmark's optimum), then SummariseGrid and write OUT/plan.json,
// OUT/grid.json and, on commit, STATE/grid.json. The binary parses its command line and opens the bus; tests run the
// same session on an InProcessBus (transport/in_process_bus.hpp).
#include <string>

#include <nlohmann/json.hpp>

#include "fleet/fleet_process.hpp"
#include "fleet/grid_summary.hpp"
#include "fleet/negotiation_agent.hpp"
#include "fleet/plan_builder.hpp"
#include "transport/bus.hpp"

namespace pevsched {

struct GridSessionOptions {
  std::string out_dir;           // plan.json and grid.json; empty: none written
  std::string state_dir = "state";  // grid.json, the plan in force, written on commit
  int benchmark_wait_ms = 30000;    // wait this long for pev-benchmark's optimum
};

struct GridReport : SessionReport {
  bool negotiated = false;   // false: the horizon never started (exit kNoHorizon)
  NegotiationResult negotiation;  // the grid agent's own result
  PlanResult plan;                // what was published (and committed if plan.committed)
  GridSummary summary;            // OUT/grid.json's body (stats is summary.ToJson())
};

// Throws what the file writes throw (std::exception); the caller maps that to kFailure.
GridReport RunGridSession(const FleetProcess& fp, Bus& bus, const GridSessionOptions& options);

// plan.json / STATE/grid.json: the plan, its balance and projection, P(t) and the missing stations.
nlohmann::json PlanJson(const FleetHorizon& h, const PlanResult& plan);

}  // namespace pevsched
