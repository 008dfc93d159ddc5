#pragma once
// The grid signal on a horizon's slots (docs/openadr.md "From events to slots"): per slot the
// import cap P(t) and the grid price, and which event set each. Pure: the caller gives the
// slots' UTC start times, the time the signal was fetched and the time now.
//
//   cap(t):   the tightest IMPORT_CAPACITY_LIMIT of every interval overlapping slot t, whatever
//             its event; no interval: the default cap.
//   price(t): the PRICE of the interval overlapping slot t the longest (ties: the first event
//             listed); none: NaN (the station keeps its tariff).
//   stale:    fetched more than stale_after_s before now (or never): every cap is
//             min(safe cap, the cap above) and no slot has a grid price.
#include <string>
#include <vector>

#include "grid_signal/openadr_events.hpp"

namespace pevsched {

struct SignalPolicy {
  double default_cap_kw = 0.0;
  double safe_cap_kw = 0.0;
  double stale_after_s = 300.0;
};

enum class CapSource { kEvent, kDefault, kSafe };
const char* CapSourceName(CapSource s);  // "event", "default", "safe"

struct SlotSignal {
  bool stale = false;
  std::vector<double> cap_kw;
  std::vector<double> price_per_kwh;      // NaN: no grid price in this slot
  std::vector<CapSource> cap_source;
  std::vector<std::string> cap_event;     // id of the event that set the cap, or ""
  std::vector<std::string> price_event;   // id of the event that set the price, or ""
};

SlotSignal ExpandSignal(const std::vector<SignalEvent>& events, const SignalPolicy& policy,
                        const std::vector<double>& slot_start_s, double slot_s, double fetched_s, double now_s);

}  // namespace pevsched
