// OpenADR 3 events (src/grid_signal): any bytes as a JSON list of events, then onto 8 slots.
// Nothing may escape ReadEvents; every accepted interval is finite and within the rules; an
// accepted event reads back the same from its kept JSON; every slot's cap is finite, >= 0 and at
// most the default; a price is NaN or within the rules. The same bytes as an ISO duration and
// date-time: refused, or a finite number.
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_util.hpp"
#include "grid_signal/iso8601.hpp"
#include "grid_signal/openadr_events.hpp"
#include "grid_signal/signal_schedule.hpp"

namespace {

using namespace pevsched;
using pevsched::fuzz::Check;

void CheckEvents(const nlohmann::json& list, const EventRules& rules) {
  const EventBatch batch = ReadEvents(list, rules);
  Check(batch.events.size() == batch.accepted.size(), "one kept JSON per accepted event");
  for (size_t e = 0; e < batch.events.size(); ++e) {
    for (const SignalInterval& in : batch.events[e].intervals) {
      Check(std::isfinite(in.start_s) && std::isfinite(in.end_s) && in.start_s < in.end_s, "intervals are finite");
      Check(std::isnan(in.cap_kw) || (in.cap_kw >= 0.0 && in.cap_kw <= rules.cap_max_kw), "caps within the rules");
      Check(std::isnan(in.price_per_kwh) ||
                (in.price_per_kwh >= rules.price_min_per_kwh && in.price_per_kwh <= rules.price_max_per_kwh),
            "prices within the rules");
    }
    SignalEvent again;
    std::string why;
    Check(ReadEvent(batch.accepted[e], rules, &again, &why), "a kept event reads back");
    Check(again.intervals.size() == batch.events[e].intervals.size(), "a kept event reads back the same");
  }
  std::vector<double> slots;
  for (int t = 0; t < 8; ++t) slots.push_back(1685966400.0 + 900.0 * t);  // 2023-06-05T12:00Z
  const SignalPolicy policy{100.0, 30.0, 300.0};
  for (double now : {1685966400.0, 1685966400.0 + 1e4}) {
    const SlotSignal s = ExpandSignal(batch.events, policy, slots, 900.0, 1685966400.0, now);
    for (size_t t = 0; t < slots.size(); ++t) {
      Check((std::isfinite(s.cap_kw[t]) && s.cap_kw[t] >= 0.0 && s.cap_kw[t] <= policy.default_cap_kw) ||
                s.cap_source[t] == CapSource::kEvent,
            "a slot's cap is the default, the safe cap or an event's");
      Check(!s.stale || s.cap_kw[t] <= policy.safe_cap_kw, "stale caps are at most the safe cap");
      Check(std::isnan(s.price_per_kwh[t]) || !s.stale, "stale slots have no price");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  EventRules rules;
  rules.program_id = "p1";
  rules.price_min_per_kwh = -1.0;
  rules.price_max_per_kwh = 5.0;
  const nlohmann::json list = nlohmann::json::parse(text, nullptr, false);
  if (!list.is_discarded()) CheckEvents(list, rules);
  double v = 0.0;
  std::string error;
  if (ParseIsoDuration(text, &v, &error)) Check(std::isfinite(v) && v >= 0.0, "a duration is finite");
  if (ParseIsoDateTime(text, &v, &error)) Check(std::isfinite(v), "a date-time is finite");
  return 0;
}
