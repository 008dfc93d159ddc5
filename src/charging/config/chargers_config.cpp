// The chargers: section (docs/config.md "config/fleet.yaml keys"): read strictly, every error
// naming the file, the line and the key.
#include <string>

#include "charging/config/fleet_config.hpp"

namespace pevsched {

// chargers: after fleet:, whose arrivals it constrains: a charger says what is plugged in now,
// never a reservation.
void ReadChargersSection(const ConfigNode& n, FleetConfig* c) {
  const std::string source = n.String("source", "file");
  if (source != "file" && source != "ocpp")
    n.Fail("source", "expected 'file' (the scenario's sessions) or 'ocpp' (each station's pev-charger), got '" + source + "'");
  c->chargers.ocpp = source == "ocpp";
  const int64_t slot_s = n.Int("slot_seconds", c->chargers.slot_seconds);
  if (slot_s < 60 || slot_s > 900) n.Fail("slot_seconds", "expected OCPP seconds per slot in [60, 900] (900: real time; a commit file takes 60 at least)");
  c->chargers.slot_seconds = static_cast<int>(slot_s);
  const int64_t stale = n.Int("stale_after_s", c->chargers.stale_after_s);
  if (stale < 2 || stale > 86400) n.Fail("stale_after_s", "expected seconds in [2, 86400]");
  c->chargers.stale_after_s = static_cast<int>(stale);
  c->chargers.meter_resolution_wh = n.Double("meter_resolution_wh", c->chargers.meter_resolution_wh);
  if (!(c->chargers.meter_resolution_wh >= 0 && c->chargers.meter_resolution_wh <= 1000))
    n.Fail("meter_resolution_wh", "expected the register's resolution in [0, 1000] Wh (1: whole Wh)");
  c->chargers.reserve_unverified = n.Bool("reserve_unverified", c->chargers.reserve_unverified);
  if (c->chargers.ocpp && c->arrivals == ArrivalInfo::kKnown)
    n.Fail("source", "ocpp needs fleet.arrivals plugged_in or forecast: a charger knows no reservations");
  n.RejectUnknownKeys();
}

}  // namespace pevsched
