#pragma once
// OpenADR 3 events to the intervals pevsched uses (docs/openadr.md "Events"): each event of the
// configured program is read whole or refused whole, with the reason. Pure: no network, no clock.
//
// An event's intervals take their own intervalPeriod when they have one; the others follow each
// other from the event's intervalPeriod.start, each the event's intervalPeriod.duration long
// (OpenADR 3's default interval period). Payload types read: IMPORT_CAPACITY_LIMIT (units KW,
// W or MW, scaled to kW) and PRICE (currency as configured, per KWH or MWH, scaled to per kWh);
// every payload type must be described in payloadDescriptors.
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pevsched {

struct EventRules {
  std::string program_id;       // events of other programs are skipped, not refused
  double cap_max_kw = 1e5;      // a cap above this is refused (docs/limits.md)
  double price_min_per_kwh = -10.0;  // prices outside [min, max] are refused
  double price_max_per_kwh = 10.0;
  std::string currency = "EUR";
};

inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

struct SignalInterval {
  double start_s = 0.0, end_s = 0.0;  // UTC seconds since the epoch, [start, end)
  double cap_kw = kNoValue;           // NaN: this interval sets no cap
  double price_per_kwh = kNoValue;    // NaN: no price
};

struct SignalEvent {
  std::string id, name;
  std::vector<SignalInterval> intervals;
};

struct RejectedEvent {
  std::string id;   // the event's id, or "#N" (its position) when it has none
  std::string why;
};

struct EventBatch {
  std::vector<SignalEvent> events;        // accepted, in the VTN's order
  std::vector<nlohmann::json> accepted;   // their JSON, as received (kept as the last good signal)
  std::vector<RejectedEvent> rejected;
  int other_programs = 0;                 // skipped: another program's events
};

// `events` must be a JSON array of event objects; anything else refuses every element.
EventBatch ReadEvents(const nlohmann::json& events, const EventRules& rules);

// One event; false with *why when it is refused.
bool ReadEvent(const nlohmann::json& event, const EventRules& rules, SignalEvent* out, std::string* why);

// What stays in force after a poll: every accepted event, and for each refused one the last
// good version of the same id (from `last_good`, the JSON kept from earlier polls). Events the
// VTN no longer lists are dropped.
std::vector<nlohmann::json> MergeWithLastGood(const EventBatch& batch, const std::vector<nlohmann::json>& last_good);

}  // namespace pevsched
