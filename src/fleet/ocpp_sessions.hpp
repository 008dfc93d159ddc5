#pragma once
// The station's side of its OCPP charger (chargers.source: ocpp;
// docs/ocpp.md "The station's side"): the sessions a horizon knows come from each station's pev-charger state file
// (charger_<i>.json, whose departure and need already hold the declaration or the default), the
// energy they received from its meter, and a charger offline or ignoring its profiles has its
// full power reserved; the committed row goes back to the endpoint as commit_<i>.json.
// The horizon itself is built by the one builder (charging/horizon/fleet_builder.hpp) from
// these, as from a scenario's sessions.
#include <cstdint>
#include <string>
#include <vector>

#include "charging/config/fleet_config.hpp"
#include "charging/model/fleet_types.hpp"

namespace pevsched {

// The OCPP clock (epoch seconds, UTC) at the start of absolute slot k:
// UTC(fleet.start) + k * chargers.slot_seconds.
int64_t OcppSlotUtc(const FleetConfig& config, int64_t k);

struct OcppFleetSessions {
  std::vector<Session> sessions;      // every station's, in a stable order (see OcppSessions)
  std::vector<double> delivered_kwh;  // per session: stored energy from the meter before k
  std::vector<double> meter_tolerance_kwh;  // per session: what the meter's resolution hides of it
  std::vector<double> reserved_kw;    // per station: its rating while offline, uncontrolled or not yet verified
};

// Reads every station's charger files in state_dir as horizon k sees them. A transaction
// counts when it started by the boundary of slot k (so every process of the horizon sees the
// same ones); it arrives at the first boundary at or after its start, and leaves at the
// boundary before its declared departure or the one after its end, whichever is first. Order:
// by arrival slot, station, start and id, so a later horizon only appends (the station state
// files name sessions by index). Delivered = eta * (register - meterStart) in scenario hours
// (the meter runs on the OCPP clock: times 900 / slot_seconds). Throws ConfigError on a
// corrupt file.
OcppFleetSessions OcppSessions(const FleetConfig& config, const std::string& state_dir, int64_t k,
                               int64_t now_utc);

// What a session received before k, for its horizon and its station's record: the meter's,
// unless it is within the meter's resolution (tolerance_kwh, eta * chargers.meter_resolution_wh)
// of the station's record of what its charger took (ApplyCharge, with the charger's rule,
// station.charger_*): a whole-Wh register then cannot tell them apart, and the record is the
// finer of the two. A charger that drew otherwise (ignoring its profile, an EV drawing less)
// moves the meter past the tolerance within a slot or two, and the meter wins.
double DeliveredKwh(double metered_kwh, double recorded_kwh, double tolerance_kwh);

// What the meters saw: the fleet's mean power (kW) in each slot k0..k1, summed over every
// station's transactions from their register readings (linear between two readings, none
// before the first or after the last), in OCPP seconds (chargers.slot_seconds per slot). The
// grid's truth on an OCPP day, whatever the plans said: pev-day scores it against P(t).
std::vector<double> OcppMeteredFleetKw(const FleetConfig& config, const std::string& state_dir, int64_t k0, int64_t k1);

// Writes station's committed row of horizon k to STATE/commit_<station>.json, atomically.
void WriteOcppCommit(const FleetConfig& config, const std::string& state_dir, int station, int64_t k,
                     const std::vector<double>& x_kw);

}  // namespace pevsched
