// The charge point's CALLs, one handler each (docs/ocpp.md "Messages"). A handler reads only
// the fields it needs and throws PayloadError when one is missing or of the wrong type; the
// charger's own schema checks do the rest.
#include <cmath>

#include <fmt/format.h>

#include "charger/link.hpp"
#include "charger/profile.hpp"
#include "charger/utc_time.hpp"

namespace pevsched::charger {
namespace {

using nlohmann::json;
using ocpp::ErrorCode;

const json& Need(const json& p, const char* key) {
  if (!p.is_object() || !p.contains(key))
    throw PayloadError{ErrorCode::kOccurrenceConstraintViolation, fmt::format("missing required field {}", key)};
  return p.at(key);
}

int64_t Int(const json& p, const char* key) {
  const json& v = Need(p, key);
  if (!v.is_number_integer()) throw PayloadError{ErrorCode::kTypeConstraintViolation, fmt::format("{}: expected an integer", key)};
  return v.get<int64_t>();
}

std::string Str(const json& p, const char* key) {
  const json& v = Need(p, key);
  if (!v.is_string()) throw PayloadError{ErrorCode::kTypeConstraintViolation, fmt::format("{}: expected a string", key)};
  return v.get<std::string>();
}

int64_t Time(const json& p, const char* key) {
  const auto t = ParseUtc(Str(p, key));
  if (!t) throw PayloadError{ErrorCode::kPropertyConstraintViolation, fmt::format("{}: expected an RFC 3339 time", key)};
  return *t;
}

// A sampledValue's value: a string in 1.6, a number in 2.0.1 (either is read).
double Value(const json& sample) {
  const json& v = Need(sample, "value");
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    try {
      size_t used = 0;
      const double d = std::stod(v.get<std::string>(), &used);
      if (used == v.get<std::string>().size() && std::isfinite(d)) return d;
    } catch (const std::exception&) {
    }
  }
  throw PayloadError{ErrorCode::kTypeConstraintViolation, "sampledValue.value: expected a decimal number"};
}

// The unit of an energy register: 1.6 "unit", 2.0.1 "unitOfMeasure.unit"; Wh when absent.
double WhPerUnit(const json& sample) {
  std::string unit = "Wh";
  if (sample.contains("unit") && sample["unit"].is_string()) unit = sample["unit"];
  if (sample.contains("unitOfMeasure") && sample["unitOfMeasure"].is_object())
    unit = sample["unitOfMeasure"].value("unit", "Wh");
  const int multiplier = sample.contains("unitOfMeasure") ? sample["unitOfMeasure"].value("multiplier", 0) : 0;
  const double scale = std::pow(10.0, multiplier);
  if (unit == "Wh") return scale;
  if (unit == "kWh") return 1000.0 * scale;
  throw PayloadError{ErrorCode::kPropertyConstraintViolation,
                     fmt::format("Energy.Active.Import.Register in {}: expected Wh or kWh", unit)};
}

json IdAccepted(ocpp::Version v) {
  return v == ocpp::Version::kOcpp16 ? json{{"idTagInfo", {{"status", "Accepted"}}}}
                                     : json{{"idTokenInfo", {{"status", "Accepted"}}}};
}

}  // namespace

const std::map<std::string, ChargePointLink::Handler>& ChargePointLink::Handlers() {
  static const std::map<std::string, Handler> handlers = {
      {"BootNotification", &ChargePointLink::BootNotification},
      {"Heartbeat", &ChargePointLink::Heartbeat},
      {"StatusNotification", &ChargePointLink::StatusNotification},
      {"Authorize", &ChargePointLink::Authorize},
      {"StartTransaction", &ChargePointLink::StartTransaction},
      {"StopTransaction", &ChargePointLink::StopTransaction},
      {"TransactionEvent", &ChargePointLink::TransactionEvent},
      {"MeterValues", &ChargePointLink::MeterValues},
      {"NotifyEVChargingNeeds", &ChargePointLink::NotifyEVChargingNeeds},
  };
  return handlers;
}

json ChargePointLink::BootNotification(const json&) {
  return {{"status", "Accepted"}, {"currentTime", FormatUtc(now_())}, {"interval", config_.heartbeat_s}};
}

json ChargePointLink::Heartbeat(const json&) { return {{"currentTime", FormatUtc(now_())}}; }

json ChargePointLink::StatusNotification(const json& p) {
  Int(p, version_ == ocpp::Version::kOcpp16 ? "connectorId" : "evseId");
  return json::object();
}

json ChargePointLink::Authorize(const json&) { return IdAccepted(version_); }

Transaction& ChargePointLink::Start(const std::string& id, int connector, int64_t at, double meter_start_wh) {
  Transaction& t = state_->transactions[id];
  t.id = id;
  t.connector = connector;
  t.started_utc = at;
  t.meter_start_wh = meter_start_wh;
  t.register_wh = meter_start_wh;
  t.register_utc = at;
  if (meter_start_wh >= 0) t.readings[at] = meter_start_wh;
  t.departure_utc = at + static_cast<int64_t>(std::llround(config_.default_departure_h * 3600));
  t.need_wh = config_.default_energy_kwh * 1000.0;
  t.profile_id = state_->next_profile_id++;
  return t;
}

json ChargePointLink::StartTransaction(const json& p) {
  const int connector = static_cast<int>(Int(p, "connectorId"));
  const int64_t at = Time(p, "timestamp");
  const double meter_start = static_cast<double>(Int(p, "meterStart"));
  json answer = IdAccepted(version_);
  // A replay cached during an outage (pitfall 1) carries the same connector, start and reading:
  // it gets the id it had, and nothing is counted twice.
  for (const auto& [id, t] : state_->transactions)
    if (t.connector == connector && t.started_utc == at && t.meter_start_wh == meter_start) {
      answer["transactionId"] = std::stoll(id);
      return answer;
    }
  // An open transaction on the same connector was never stopped (its StopTransaction lost):
  // it ended when this one began.
  if (Transaction* old = state_->OpenOn(connector)) old->ended_utc = at;
  const int64_t id = state_->next_transaction_id++;
  const Transaction& t = Start(std::to_string(id), connector, at, meter_start);
  Save();  // first: a pending declaration applies here, before the profile takes its departure
  QueueProfile(t);
  answer["transactionId"] = id;
  return answer;
}

json ChargePointLink::StopTransaction(const json& p) {
  const std::string id = std::to_string(Int(p, "transactionId"));
  const int64_t at = Time(p, "timestamp");
  const double meter_stop = static_cast<double>(Int(p, "meterStop"));
  const auto it = state_->transactions.find(id);
  if (it != state_->transactions.end()) {
    it->second.register_wh = std::max(it->second.meter_start_wh, meter_stop);
    it->second.register_utc = at;
    it->second.readings[at] = it->second.register_wh;
    if (it->second.Open()) it->second.ended_utc = at;
    Save();
  }
  return json::object();  // 1.6: idTagInfo only when an idTag was sent
}

json ChargePointLink::TransactionEvent(const json& p) {
  const std::string type = Str(p, "eventType");
  const int64_t at = Time(p, "timestamp");
  const std::string id = Str(Need(p, "transactionInfo"), "transactionId");
  auto it = state_->transactions.find(id);
  if (it == state_->transactions.end()) {
    // The first event we hear of (Started, or an Updated after our state was lost) opens it.
    const int evse = p.contains("evse") ? static_cast<int>(Int(p["evse"], "id")) : 1;
    if (Transaction* old = state_->OpenOn(evse)) old->ended_utc = at;
    it = state_->transactions.find(Start(id, evse, at, -1).id);
  }
  Transaction& t = it->second;
  if (p.contains("meterValue")) Reading(&t, p["meterValue"]);
  if (type == "Ended" && t.Open()) t.ended_utc = at;
  Save();  // first: a pending declaration applies here, before the profile takes its departure
  if (type == "Started") QueueProfile(t);
  return json::object();
}

json ChargePointLink::MeterValues(const json& p) {
  const int connector = static_cast<int>(Int(p, version_ == ocpp::Version::kOcpp16 ? "connectorId" : "evseId"));
  Transaction* t = nullptr;
  if (version_ == ocpp::Version::kOcpp16 && p.contains("transactionId")) {
    const auto it = state_->transactions.find(std::to_string(Int(p, "transactionId")));
    if (it != state_->transactions.end()) t = &it->second;
  }
  if (!t) t = state_->OpenOn(connector);
  const json& values = Need(p, "meterValue");
  if (t) {
    Reading(t, values);
    Save();
  }
  return json::object();
}

json ChargePointLink::NotifyEVChargingNeeds(const json& p) {
  const json& needs = Need(p, "chargingNeeds");
  Transaction* t = state_->OpenOn(static_cast<int>(Int(p, "evseId")));
  if (!t) return {{"status", "Rejected"}};
  if (needs.contains("departureTime")) t->departure_utc = Time(needs, "departureTime");
  for (const char* kind : {"acChargingParameters", "dcChargingParameters"})
    if (needs.contains(kind) && needs[kind].contains("energyAmount"))
      t->need_wh = std::max(0.0, Value(json{{"value", needs[kind]["energyAmount"]}}));
  const json* ac = needs.contains("acChargingParameters") ? &needs["acChargingParameters"] : nullptr;
  if (ac && ac->contains("evMaxCurrent") && t->ev_max_w <= 0)  // a declared limit is finer than whole amps
    t->ev_max_w = std::max(0.0, Value(json{{"value", (*ac)["evMaxCurrent"]}})) * config_.voltage_v * config_.phases;
  t->needs_source = "charger";
  Save();
  // K15.FR.07 wants a TxProfile in reply: the one from the commit in force, if any.
  QueueProfile(*t);
  return {{"status", "Accepted"}};
}

void ChargePointLink::Reading(Transaction* t, const json& meter_values) {
  if (!meter_values.is_array()) throw PayloadError{ErrorCode::kTypeConstraintViolation, "meterValue: expected an array"};
  for (const json& mv : meter_values) {
    const int64_t at = Time(mv, "timestamp");
    for (const json& sample : Need(mv, "sampledValue")) {
      if (sample.value("measurand", "Energy.Active.Import.Register") != "Energy.Active.Import.Register") continue;
      const double wh = Value(sample) * WhPerUnit(sample);
      if (wh < 0) throw PayloadError{ErrorCode::kPropertyConstraintViolation, "an energy register below 0"};
      if (t->meter_start_wh < 0) t->meter_start_wh = wh;  // 2.0.1 without a Transaction.Begin sample
      if (at < t->register_utc) continue;                // older than what we have: a replay
      const double previous_wh = t->register_wh;
      const int64_t previous_utc = t->register_utc;
      t->register_wh = wh;
      t->register_utc = at;
      t->readings[at] = wh;
      CheckObeys(t, previous_wh, previous_utc);
    }
  }
}

}  // namespace pevsched::charger
