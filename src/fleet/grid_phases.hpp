#pragma once
// pev-grid's session as named phases (RunGridSession calls them in this order), each usable on
// its own on any Bus, so a test can drive one phase on an InProcessBus against scripted peers.
#include <optional>
#include <vector>

#include "fleet/fleet_process.hpp"
#include "fleet/fleet_publisher.hpp"
#include "fleet/negotiation_agent.hpp"
#include "fleet/plan_builder.hpp"
#include "transport/bus.hpp"

#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"

namespace pevsched {

// What every phase of one grid session shares: the horizon, the bus, the one receive screen
// and the one publisher (header stamps and sequence numbers).
struct GridContext {
  GridContext(const FleetProcess& process, Bus& b)
      : fp(process),
        h(process.horizon),
        bus(b),
        inbox(b, process.channels, InboxFor(process.horizon, process.horizon.stations), process.negotiation),
        publisher(b, process.horizon.fleet_id, process.horizon.horizon_id, process.horizon.stations) {}

  const FleetProcess& fp;
  const FleetHorizon& h;
  Bus& bus;
  FleetInbox inbox;
  FleetPublisher publisher;
};

// Announces the horizon (start = 0) with the grid agent's own problem until every station has
// published its problem, or the start-up timeout; then, if anyone answered, starts it (start = 1,
// `present` = who answered). Returns the start announcement, or nothing if nobody answered.
std::optional<pev::horizon_t> AnnounceHorizon(GridContext& g);

// Tells stations that missed the final decision that negotiation is over (a PENDING plan and
// the agent's last messages, repeated) until every present station's allocation is in, or four
// round timeouts and a second; then builds the plan from what came in (BuildPlan).
PlanResult CollectAllocations(GridContext& g, NegotiationAgent& agent, const std::vector<int8_t>& present,
                              const NegotiationResult& r);

// The plan as published: committed or not, its rows, balance and projection.
pev::plan_t PlanMessage(const FleetHorizon& h, const PlanResult& plan);

// Publishes the plan, answers late allocations with it while waiting up to `benchmark_wait_ms`
// for pev-benchmark's optimum, and until the stations are quiet (3 s at most).
void CommitPlan(GridContext& g, const PlanResult& plan, int64_t iteration, int benchmark_wait_ms);

}  // namespace pevsched
