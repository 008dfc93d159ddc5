// What an operator's or driver's app declares for a session the charger says nothing about
// (1.6 has no message for it; a 2.0.1 charger without ISO 15118 sends none): departure and
// energy, in STATE_DIR/declared_<station>.json, written atomically by pev-declare, its one
// writer, and polled by pev-charger. docs/ocpp.md "Declarations".
#pragma once

#include <cstdint>
#include <string>

#include "charger/charger_state.hpp"

namespace pevsched::charger {

struct Declaration {
  int connector = 1;
  int64_t departure_utc = 0;
  double energy_wh = 0;
  double max_power_w = 0;    // the EV's AC limit, 0 = not declared
  int64_t declared_utc = 0;  // when pev-declare wrote it
  bool operator==(const Declaration&) const = default;
};

std::string DeclarationPath(const std::string& dir, int station);
Declaration ReadDeclaration(const std::string& path);  // ConfigError (file, line, key) when malformed
void WriteDeclaration(const std::string& path, const Declaration& d);

// Applies `d` to the transaction open on its connector: its departure and energy unless the
// charger itself sent the needs (NotifyEVChargingNeeds wins: it comes from the EV); its AC limit
// always (the operator knows the EV's model; evMaxCurrent is in whole amps). False when no transaction is open
// there: the declaration waits for the next one to start (the driver declared before plugging in).
bool ApplyDeclaration(const Declaration& d, ChargerState* state);

}  // namespace pevsched::charger
