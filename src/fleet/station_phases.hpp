#pragma once
// pev-station's session as named phases (RunStationSession calls them in this order), each
// usable on its own on any Bus, so a test can drive one phase on an InProcessBus.
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "fleet/fleet_process.hpp"
#include "fleet/fleet_publisher.hpp"
#include "fleet/negotiation_agent.hpp"
#include "transport/bus.hpp"

#include "pev/allocation_t.hpp"
#include "pev/horizon_t.hpp"

namespace pevsched {

// What every phase of one station's session shares: the horizon, which station, the bus, the
// one receive screen and the one publisher. The process is the station's own copy: AwaitStart
// may rebuild its horizon under the grid's announced signal (AdoptAnnouncedSignal).
struct StationContext {
  StationContext(FleetProcess& process, Bus& b, int station)
      : fp(process),
        h(process.horizon),
        self(station),
        bus(b),
        inbox(b, process.channels, InboxFor(process.horizon, station), process.negotiation),
        publisher(b, process.horizon.fleet_id, process.horizon.horizon_id, station) {}

  FleetProcess& fp;
  const FleetHorizon& h;  // fp.horizon
  const int self;
  Bus& bus;
  FleetInbox inbox;
  FleetPublisher publisher;
  int signal_adopted_slots = 0;  // slots where the grid's signal differed from this station's read
};

// Answers every announcement with this station's problem until the grid says start; the start
// announcement, or nothing after the start-up timeout. The problem is built after the first
// announcement heard, under the signal it announces (AdoptAnnouncedSignal; says so when the
// station's own read differed).
std::optional<pev::horizon_t> AwaitStart(StationContext& s);

// kOk if the grid runs this station's config and admitted it; else why not (and says so).
ServiceExit Admission(const StationContext& s, const pev::horizon_t& start);

// The allocation this station reports: its x, f, and per incident edge what was sent or applied.
pev::allocation_t AllocationMessage(const NegotiationResult& r, int slots);

// Publishes the allocation and repeats it until the final (not PENDING) plan arrives, or the
// start-up timeout; true if it arrived.
bool AwaitPlan(StationContext& s, pev::allocation_t alloc, int64_t iteration);

// The exit code: kOk on a committed plan; kGridSilent if no plan came and the grid fell silent
// during the negotiation; else kNotCommitted.
ServiceExit StationExit(const StationContext& s, bool got_plan, const NegotiationResult& r);

// Applies slot k to the state file: the committed plan's power, or, when the horizon committed
// nothing, the plan in force (an earlier horizon's); adds what was applied to `stats`.
void ApplySlot(StationContext& s, const std::string& state_dir, bool committed, nlohmann::json* stats);

}  // namespace pevsched
