// pev-declare: an operator's or driver's app declares a session's departure and energy to its
// station's pev-charger (docs/ocpp.md "Declarations"). Writes STATE/declared_<station>.json
// atomically; pev-charger applies it to the session on that connector.
#include <iostream>

#include <CLI/CLI.hpp>

#include "charger/declaration.hpp"
#include "charger/utc_time.hpp"
#include "config/config_error.hpp"

using namespace pevsched;

int main(int argc, char** argv) {
  CLI::App app{"pev-declare: a session's departure and energy, for pev-charger"};
  std::string state_dir, departure;
  int station = 0;
  charger::Declaration d;
  double energy_kwh = 0, max_power_kw = 0;
  app.add_option("--state-dir", state_dir, "pev-charger's --state-dir")->required();
  app.add_option("--station", station, "the station index (its ocpp.station)")->check(CLI::NonNegativeNumber);
  app.add_option("--connector", d.connector, "connectorId / evseId (1)")->check(CLI::Range(1, 1000));
  app.add_option("--departure", departure, "departure time, RFC 3339 (2027-01-01T17:30:00Z)")->required();
  app.add_option("--energy-kwh", energy_kwh, "energy the EV needs, kWh")->required()->check(CLI::Range(0.0, 200.0));
  app.add_option("--max-power-kw", max_power_kw, "the EV's AC limit, kW (0: not declared)")->check(CLI::Range(0.0, 1000.0));
  CLI11_PARSE(app, argc, argv);
  const auto at = charger::ParseUtc(departure);
  if (!at) {
    std::cerr << "pev-declare: --departure: expected an RFC 3339 time with a zone, got " << departure << "\n";
    return 2;
  }
  d.departure_utc = *at;
  d.energy_wh = energy_kwh * 1000.0;
  d.max_power_w = max_power_kw * 1000.0;
  d.declared_utc = charger::NowUtc();
  try {
    charger::WriteDeclaration(charger::DeclarationPath(state_dir, station), d);
  } catch (const std::exception& e) {
    std::cerr << "pev-declare: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
