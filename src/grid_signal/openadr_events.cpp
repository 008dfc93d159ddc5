#include "grid_signal/openadr_events.hpp"

#include <cmath>
#include <map>

#include <fmt/format.h>

#include "grid_signal/iso8601.hpp"

namespace pevsched {
namespace {

using nlohmann::json;

// What one payload type's descriptor says: the factor to pevsched's unit (kW, per kWh).
struct Descriptor {
  double scale = 1.0;
};

const json* Member(const json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

bool String(const json& object, const char* key, std::string* out) {
  const json* v = Member(object, key);
  if (!v || !v->is_string()) return false;
  *out = v->get<std::string>();
  return true;
}

// payloadDescriptors: the units of IMPORT_CAPACITY_LIMIT and the currency and units of PRICE.
bool ReadDescriptors(const json& event, const EventRules& rules, std::map<std::string, Descriptor>* out,
                     std::string* why) {
  const json* list = Member(event, "payloadDescriptors");
  if (!list) return true;
  if (!list->is_array()) return (*why = "payloadDescriptors: expected an array"), false;
  for (const json& d : *list) {
    std::string type, units, currency;
    if (!String(d, "payloadType", &type)) return (*why = "payloadDescriptors: a payloadType is missing"), false;
    String(d, "units", &units);
    Descriptor desc;
    if (type == "IMPORT_CAPACITY_LIMIT") {
      static const std::map<std::string, double> kPower = {{"KW", 1.0}, {"W", 1e-3}, {"MW", 1e3}};
      const auto u = kPower.find(units);
      if (u == kPower.end())
        return (*why = fmt::format("IMPORT_CAPACITY_LIMIT: unknown units '{}' (expected KW, W or MW)", units)), false;
      desc.scale = u->second;
    } else if (type == "PRICE") {
      static const std::map<std::string, double> kEnergy = {{"KWH", 1.0}, {"MWH", 1e-3}};
      const auto u = kEnergy.find(units.empty() ? std::string("KWH") : units);
      if (u == kEnergy.end())
        return (*why = fmt::format("PRICE: unknown units '{}' (expected KWH or MWH)", units)), false;
      if (!String(d, "currency", &currency) || currency != rules.currency)
        return (*why = fmt::format("PRICE: currency '{}' is not the configured {}", currency, rules.currency)), false;
      desc.scale = u->second;
    } else {
      return (*why = fmt::format("unknown payload type '{}' (expected IMPORT_CAPACITY_LIMIT or PRICE)", type)), false;
    }
    (*out)[type] = desc;
  }
  return true;
}

// start and duration of an intervalPeriod object; either may be absent (NaN).
bool ReadPeriod(const json& period, double* start_s, double* duration_s, std::string* why) {
  std::string text;
  if (const json* s = Member(period, "start")) {
    if (!s->is_string() || !ParseIsoDateTime(s->get<std::string>(), start_s, why))
      return (*why = "intervalPeriod.start: " + (s->is_string() ? *why : std::string("expected a string"))), false;
  }
  if (const json* d = Member(period, "duration")) {
    if (!d->is_string() || !ParseIsoDuration(d->get<std::string>(), duration_s, why))
      return (*why = "intervalPeriod.duration: " + (d->is_string() ? *why : std::string("expected a string"))), false;
    if (!(*duration_s > 0.0)) return (*why = "intervalPeriod.duration: must be longer than zero"), false;
  }
  return true;
}

// One payload's first value, checked against the rules and scaled.
bool ReadPayload(const json& payload, const std::map<std::string, Descriptor>& descriptors, const EventRules& rules,
                 SignalInterval* interval, std::string* why) {
  std::string type;
  if (!String(payload, "type", &type)) return (*why = "a payload has no type"), false;
  const auto d = descriptors.find(type);
  if (d == descriptors.end()) {
    if (type != "IMPORT_CAPACITY_LIMIT" && type != "PRICE")
      return (*why = fmt::format("unknown payload type '{}' (expected IMPORT_CAPACITY_LIMIT or PRICE)", type)), false;
    return (*why = fmt::format("{}: no payloadDescriptor gives its units", type)), false;
  }
  const json* values = Member(payload, "values");
  if (!values || !values->is_array() || values->size() != 1 || !(*values)[0].is_number())
    return (*why = fmt::format("{}: values must be one number", type)), false;
  const double v = (*values)[0].get<double>() * d->second.scale;
  if (type == "IMPORT_CAPACITY_LIMIT") {
    if (!std::isfinite(v) || v < 0.0 || v > rules.cap_max_kw)
      return (*why = fmt::format("IMPORT_CAPACITY_LIMIT {} kW: expected a number in [0, {}]", v, rules.cap_max_kw)),
             false;
    interval->cap_kw = v;
  } else {
    if (!std::isfinite(v) || v < rules.price_min_per_kwh || v > rules.price_max_per_kwh)
      return (*why = fmt::format("PRICE {} {}/kWh: expected a number in [{}, {}]", v, rules.currency,
                                 rules.price_min_per_kwh, rules.price_max_per_kwh)),
             false;
    interval->price_per_kwh = v;
  }
  return true;
}

}  // namespace

bool ReadEvent(const json& event, const EventRules& rules, SignalEvent* out, std::string* why) {
  if (!event.is_object()) return (*why = "expected an event object"), false;
  SignalEvent e;
  String(event, "id", &e.id);
  String(event, "eventName", &e.name);
  std::map<std::string, Descriptor> descriptors;
  if (!ReadDescriptors(event, rules, &descriptors, why)) return false;
  double start_s = kNoValue, duration_s = kNoValue;
  if (const json* p = Member(event, "intervalPeriod"))
    if (!ReadPeriod(*p, &start_s, &duration_s, why)) return false;
  const json* intervals = Member(event, "intervals");
  if (!intervals || !intervals->is_array() || intervals->empty())
    return (*why = "intervals: expected a non-empty array"), false;
  double next_start = start_s;
  for (size_t i = 0; i < intervals->size(); ++i) {
    const json& in = (*intervals)[i];
    SignalInterval interval;
    double own_start = next_start, own_duration = duration_s;
    if (const json* p = Member(in, "intervalPeriod"))
      if (!ReadPeriod(*p, &own_start, &own_duration, why))
        return (*why = fmt::format("interval {}: {}", i, *why)), false;
    if (std::isnan(own_start) || std::isnan(own_duration))
      return (*why = fmt::format("interval {}: no start or duration, its own or the event's", i)), false;
    interval.start_s = own_start;
    interval.end_s = own_start + own_duration;
    next_start = interval.end_s;
    const json* payloads = Member(in, "payloads");
    if (!payloads || !payloads->is_array() || payloads->empty())
      return (*why = fmt::format("interval {}: payloads: expected a non-empty array", i)), false;
    for (const json& payload : *payloads)
      if (!ReadPayload(payload, descriptors, rules, &interval, why))
        return (*why = fmt::format("interval {}: {}", i, *why)), false;
    e.intervals.push_back(interval);
  }
  *out = std::move(e);
  return true;
}

EventBatch ReadEvents(const json& events, const EventRules& rules) {
  EventBatch batch;
  if (!events.is_array()) {
    batch.rejected.push_back({"#0", "expected a JSON array of events"});
    return batch;
  }
  for (size_t i = 0; i < events.size(); ++i) {
    const json& event = events[i];
    std::string program, id, why;
    if (!String(event, "id", &id)) id = fmt::format("#{}", i);
    if (String(event, "programID", &program) && program != rules.program_id) {
      ++batch.other_programs;
      continue;
    }
    SignalEvent e;
    if (program.empty()) {
      batch.rejected.push_back({id, "programID: expected a string"});
    } else if (ReadEvent(event, rules, &e, &why)) {
      batch.events.push_back(std::move(e));
      batch.accepted.push_back(event);
    } else {
      batch.rejected.push_back({id, why});
    }
  }
  return batch;
}

std::vector<json> MergeWithLastGood(const EventBatch& batch, const std::vector<json>& last_good) {
  std::vector<json> out = batch.accepted;
  for (const RejectedEvent& r : batch.rejected)
    for (const json& old : last_good)
      if (old.is_object() && old.value("id", std::string()) == r.id) out.push_back(old);
  return out;
}

}  // namespace pevsched
