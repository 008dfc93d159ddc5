#pragma once
// Hand-written OpenADR 3 events for the grid-signal tests and the signalled fleet's.
#include <string>

#include <nlohmann/json.hpp>

namespace pevsched::test {

// 2023-06-05T00:00:00Z, from `date -u -d 2023-06-05T00:00:00Z +%s`.
inline constexpr double kMidnightUtc = 1685923200.0;

inline nlohmann::json CapDescriptor(const std::string& units = "KW") {
  return {{"objectType", "EVENT_PAYLOAD_DESCRIPTOR"}, {"payloadType", "IMPORT_CAPACITY_LIMIT"}, {"units", units}};
}
inline nlohmann::json PriceDescriptor(const std::string& currency = "EUR", const std::string& units = "KWH") {
  return {{"objectType", "EVENT_PAYLOAD_DESCRIPTOR"}, {"payloadType", "PRICE"}, {"units", units},
          {"currency", currency}};
}
inline nlohmann::json Payload(const std::string& type, const nlohmann::json& value) {
  return {{"type", type}, {"values", nlohmann::json::array({value})}};
}

// An event of program "p1" whose intervals follow each other from `start`, each `duration` long,
// one IMPORT_CAPACITY_LIMIT value each.
inline nlohmann::json CapEvent(const std::string& id, const std::string& start, const std::string& duration,
                               const std::vector<double>& caps, const std::string& program = "p1") {
  nlohmann::json intervals = nlohmann::json::array();
  for (size_t i = 0; i < caps.size(); ++i)
    intervals.push_back({{"id", i}, {"payloads", {Payload("IMPORT_CAPACITY_LIMIT", caps[i])}}});
  return {{"id", id}, {"programID", program}, {"eventName", "cut " + id},
          {"intervalPeriod", {{"start", start}, {"duration", duration}}},
          {"payloadDescriptors", {CapDescriptor()}}, {"intervals", intervals}};
}

// An event of program "p1" with one PRICE interval (EUR per kWh) from `start`, `duration` long.
inline nlohmann::json PriceEvent(const std::string& id, const std::string& start, const std::string& duration,
                                 double price_per_kwh) {
  return {{"id", id}, {"programID", "p1"}, {"eventName", "price " + id},
          {"intervalPeriod", {{"start", start}, {"duration", duration}}},
          {"payloadDescriptors", {PriceDescriptor()}},
          {"intervals", {{{"id", 0}, {"payloads", {Payload("PRICE", price_per_kwh)}}}}}};
}

}  // namespace pevsched::test
