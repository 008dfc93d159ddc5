#include "grid_signal/signal_schedule.hpp"

#include <algorithm>
#include <cmath>

namespace pevsched {

const char* CapSourceName(CapSource s) {
  switch (s) {
    case CapSource::kEvent: return "event";
    case CapSource::kDefault: return "default";
    case CapSource::kSafe: return "safe";
  }
  return "?";
}

SlotSignal ExpandSignal(const std::vector<SignalEvent>& events, const SignalPolicy& policy,
                        const std::vector<double>& slot_start_s, double slot_s, double fetched_s, double now_s) {
  const size_t T = slot_start_s.size();
  SlotSignal out;
  // NaN fetched_s (never fetched) compares false, so it is stale too.
  out.stale = !(now_s - fetched_s <= policy.stale_after_s);
  out.cap_kw.assign(T, policy.default_cap_kw);
  out.price_per_kwh.assign(T, kNoValue);
  out.cap_source.assign(T, CapSource::kDefault);
  out.cap_event.assign(T, "");
  out.price_event.assign(T, "");
  for (size_t t = 0; t < T; ++t) {
    const double a = slot_start_s[t], b = a + slot_s;
    double longest_price = 0.0;
    for (const SignalEvent& e : events)
      for (const SignalInterval& in : e.intervals) {
        const double overlap = std::min(b, in.end_s) - std::max(a, in.start_s);
        if (!(overlap > 0.0)) continue;
        if (!std::isnan(in.cap_kw) && (out.cap_source[t] != CapSource::kEvent || in.cap_kw < out.cap_kw[t])) {
          out.cap_kw[t] = in.cap_kw;
          out.cap_source[t] = CapSource::kEvent;
          out.cap_event[t] = e.id;
        }
        if (!std::isnan(in.price_per_kwh) && overlap > longest_price) {
          longest_price = overlap;
          out.price_per_kwh[t] = in.price_per_kwh;
          out.price_event[t] = e.id;
        }
      }
    if (out.stale) {
      out.price_per_kwh[t] = kNoValue;
      out.price_event[t] = "";
      if (policy.safe_cap_kw <= out.cap_kw[t]) {
        out.cap_kw[t] = policy.safe_cap_kw;
        out.cap_source[t] = CapSource::kSafe;
        out.cap_event[t] = "";
      }
    }
  }
  return out;
}

}  // namespace pevsched
