// pev-charger's `ocpp:` config section: where the endpoint listens, which charge point may
// connect and how, and what the charger can take (unit, phases, periods, stack level).
// docs/config.md "ocpp keys" lists every key; docs/ocpp.md "pev-charger" says why each default.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "config/config_node.hpp"
#include "ocpp/charging_limit.hpp"

namespace pevsched::charger {

using ocpp::RateUnit;  // OCPP's chargingRateUnit "W" or "A"

struct OcppConfig {
  std::string listen_address = "127.0.0.1";
  int port = 0;
  std::string charge_point_id;  // the path /<id> the charger connects to
  RateUnit rate_unit = RateUnit::kW;
  int phases = 3;
  double voltage_v = 230.0;  // phase-to-neutral
  int stack_level = 1;       // of the TxProfile; the TxDefaultProfile sits at 0
  int max_periods = 24;      // ChargingScheduleMaxPeriods / PeriodsPerSchedule
  double safe_share_kw = 0;  // the TxDefaultProfile's limit (pitfall 9)
  double min_current_a = 0;  // per phase: a limit in (0, this) goes out as 0 (pitfall 8); 0 = off
  int heartbeat_s = 300;
  int meter_interval_s = 0;  // MeterValueSampleInterval / TxUpdatedInterval set at each connection; 0: the charger's
  int security_profile = 2;  // 1: Basic auth over ws, 2: Basic auth over TLS
  bool allow_insecure = false;  // profile 1 off loopback
  std::string password;         // read from password_file, never printed
  std::string password_file;
  std::string tls_cert_file;
  std::string tls_key_file;
  double call_timeout_s = 30.0;  // a CALL unanswered this long is sent again
  int max_frame_bytes = 65536;
  int station = 0;               // names the state file
  double default_departure_h = 8.0;   // sessions that declare nothing (docs/ocpp.md "Sessions and the state file")
  double default_energy_kwh = 20.0;
  int slot_minutes = 15;

  // What this charger takes of a limit (ocpp/charging_limit.hpp): unit, phases, voltage and
  // minimum current; the fleet's station.charger_* keys must say the same.
  ocpp::ChargerResolution Resolution() const { return {rate_unit, phases, voltage_v, min_current_a}; }
};

// Reads root["ocpp"] strictly: every key type- and range-checked, unknown keys refused, the
// password file read (ConfigError naming file, line and key otherwise; tools exit 2).
// `allow_insecure_flag` is the command line's --allow-insecure.
OcppConfig LoadOcppConfig(const ConfigNode& root, bool allow_insecure_flag);
// What --describe prints: every setting, the password replaced by its length.
nlohmann::json Describe(const OcppConfig& config);
std::string ToString(RateUnit unit);

// Loopback: 127.0.0.0/8, ::1 or "localhost" (profile 1 is allowed there without the flag).
bool IsLoopback(const std::string& address);

}  // namespace pevsched::charger
