#include "protocol/message_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pevsched {
namespace {

bool Finite(double v) { return std::isfinite(v); }
bool Finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}
bool Finite(const std::vector<std::vector<double>>& v) {
  return std::all_of(v.begin(), v.end(), [](const auto& row) { return Finite(row); });
}
template <class V>
bool Sized(const V& v, int32_t n) {
  return n >= 0 && v.size() == static_cast<size_t>(n);
}
template <class V>
bool Sized(const std::vector<V>& v, int32_t rows, int32_t cols) {
  return Sized(v, rows) && std::all_of(v.begin(), v.end(), [&](const V& r) { return Sized(r, cols); });
}

bool Power(double v) { return std::fabs(v) <= kMaxPowerKw; }
bool Power(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return Power(x); });
}
bool Power(const std::vector<std::vector<double>>& v) {
  return std::all_of(v.begin(), v.end(), [](const auto& row) { return Power(row); });
}
bool Text(const std::string& s) { return s.size() <= kMaxTextBytes && Utf8Valid(s); }
template <class V>
bool AllIn(const V& v, int lo, int hi) {
  return std::all_of(v.begin(), v.end(), [&](auto x) { return x >= lo && x <= hi; });
}

}  // namespace

bool Utf8Valid(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t extra = 0;
    uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;  // truncated sequence
    for (size_t k = 1; k <= extra; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not UTF-8.
    static constexpr uint32_t kMin[4] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += extra + 1;
  }
  return true;
}

bool ValuesOk(const pev::header_t&) { return true; }
namespace {

// The signal record: codes known, either every slot from the file or none, each index into the
// event table (a cap's event exactly where the source is an event), the safe cap and no grid
// price only when stale (docs/openadr.md "From events to slots").
bool SignalRecordOk(const pev::horizon_t& m) {
  using H = pev::horizon_t;
  if (!ShapeOk(m)) return false;  // the indices below rely on the sizes
  if (!AllIn(m.cap_source, H::CAP_FILE, H::CAP_SAFE) || (m.signal_stale != 0 && m.signal_stale != 1)) return false;
  const auto file = std::count(m.cap_source.begin(), m.cap_source.end(), H::CAP_FILE);
  if (file != 0 && (file != m.slots || m.signal_stale != 0 || m.num_events != 0)) return false;
  for (int32_t t = 0; t < m.slots; ++t) {
    // The values: none from the file; a cap >= 0; a price only where an event set one.
    if (file != 0 && (m.signal_cap_kw[t] != 0.0 || m.grid_price[t] != 0.0)) return false;
    if (m.signal_cap_kw[t] < 0.0 || (m.price_event[t] < 0 && m.grid_price[t] != 0.0)) return false;
    const bool by_event = m.cap_source[t] == H::CAP_EVENT;
    if (by_event != (m.cap_event[t] >= 0) || m.cap_event[t] < -1 || m.cap_event[t] >= m.num_events) return false;
    if (m.cap_source[t] == H::CAP_SAFE && !m.signal_stale) return false;  // the safe cap is the stale fallback
    if (m.price_event[t] < -1 || m.price_event[t] >= m.num_events || (m.signal_stale && m.price_event[t] >= 0))
      return false;
  }
  return std::all_of(m.event_id.begin(), m.event_id.end(), [](const std::string& id) { return !id.empty() && Text(id); });
}

}  // namespace

std::string FitText(const std::string& text) {
  if (text.size() <= kMaxTextBytes) return text;
  size_t cut = kMaxTextBytes - 3;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut) + "...";
}

bool ValuesOk(const pev::horizon_t& m) {
  return Power(m.available_kw) && Power(m.signal_cap_kw) && (m.start == 0 || m.start == 1) && AllIn(m.present, 0, 1) &&
         SignalRecordOk(m);
}
bool ValuesOk(const pev::agent_problem_t& m) { return Power(m.x0) && AllIn(m.active, 0, 1); }
bool ValuesOk(const pev::gradient_t& m) {
  return Power(m.x) && Power(m.echo_applied) && m.finished >= pev::gradient_t::GOING_ON &&
         m.finished <= pev::gradient_t::FINISH_PREVIOUS && Text(m.criterion);
}
bool ValuesOk(const pev::flux_t& m) { return Power(m.cumulative) && Power(m.last); }
bool ValuesOk(const pev::allocation_t& m) {
  return Power(m.x) && Power(m.applied) && m.iterations >= 0 && AllIn(m.owner, 0, 1) && Text(m.termination);
}
bool ValuesOk(const pev::plan_t& m) {
  return Power(m.x) && Power(m.s) && m.committed >= pev::plan_t::PENDING &&
         m.committed <= pev::plan_t::COMMITTED && Text(m.reason);
}
bool ValuesOk(const pev::benchmark_t& m) { return Power(m.x_star) && Text(m.status); }


DropReason CheckHeader(const pev::header_t& h, const HeaderFilter& f) {
  if (h.fleet_id != f.fleet_id) return DropReason::kForeignFleet;
  if (h.horizon_id != f.horizon_id) return DropReason::kForeignHorizon;
  const bool in_range = h.sender_id >= f.sender_min && h.sender_id <= f.sender_max;
  if (!in_range && std::find(f.extra_senders.begin(), f.extra_senders.end(), h.sender_id) ==
                       f.extra_senders.end())
    return DropReason::kUnknownSender;
  if (h.iteration < f.min_iteration) return DropReason::kStaleIteration;
  return DropReason::kNone;
}

bool AllFinite(const pev::header_t&) { return true; }
bool AllFinite(const pev::horizon_t& m) {
  return Finite(m.available_kw) && Finite(m.signal_cap_kw) && Finite(m.grid_price);
}
bool AllFinite(const pev::agent_problem_t& m) {
  return Finite(m.a) && Finite(m.x0) && Finite(m.price_per_kwh) && Finite(m.slot_h) &&
         Finite(m.gamma) && Finite(m.eta) && Finite(m.energy_weight) &&
         Finite(m.target_energy_kwh) && Finite(m.target_p_max_kw) &&
         Finite(m.target_value_per_kwh) && Finite(m.penalty_weight) && Finite(m.grid_quadratic) &&
         Finite(m.grid_sigma);
}
bool AllFinite(const pev::gradient_t& m) {
  return Finite(m.z) && Finite(m.x) && Finite(m.f) && Finite(m.spread_hi) &&
         Finite(m.spread_lo) && Finite(m.echo_applied);
}
bool AllFinite(const pev::flux_t& m) { return Finite(m.cumulative) && Finite(m.last); }
bool AllFinite(const pev::allocation_t& m) {
  return Finite(m.x) && Finite(m.f) && Finite(m.applied);
}
bool AllFinite(const pev::plan_t& m) {
  return Finite(m.x) && Finite(m.s) && Finite(m.balance_error_rel) && Finite(m.projection_kw) &&
         Finite(m.projection_total_kw);
}
bool AllFinite(const pev::benchmark_t& m) {
  return Finite(m.f_star) && Finite(m.x_star) && Finite(m.lambda_star) && Finite(m.solve_s);
}

bool ShapeOk(const pev::header_t&) { return true; }
bool ShapeOk(const pev::horizon_t& m) {
  return Sized(m.available_kw, m.slots) && Sized(m.present, m.stations) && Sized(m.cap_source, m.slots) &&
         Sized(m.cap_event, m.slots) && Sized(m.price_event, m.slots) && Sized(m.signal_cap_kw, m.slots) &&
         Sized(m.grid_price, m.slots) && m.num_events <= 2 * m.slots &&
         Sized(m.event_id, m.num_events);
}
bool ShapeOk(const pev::agent_problem_t& m) {
  return Sized(m.active, m.slots) && Sized(m.x0, m.slots) && Sized(m.price_per_kwh, m.slots) &&
         Sized(m.target_from_slot, m.num_targets) && Sized(m.target_to_slot, m.num_targets) &&
         Sized(m.target_energy_kwh, m.num_targets) && Sized(m.target_p_max_kw, m.num_targets) &&
         Sized(m.target_value_per_kwh, m.num_targets);
}
bool ShapeOk(const pev::gradient_t& m) {
  return m.num_active <= m.slots && Sized(m.z, m.num_active) && Sized(m.x, m.num_active) &&
         Sized(m.spread_hi, m.num_spread) && Sized(m.spread_lo, m.num_spread) &&
         Sized(m.echo_owner, m.num_echoes) && Sized(m.echo_applied, m.num_echoes, m.num_active);
}
bool ShapeOk(const pev::flux_t& m) {
  return m.num_active <= m.slots && Sized(m.peer, m.num_edges) &&
         Sized(m.cumulative, m.num_edges, m.num_active) && Sized(m.last, m.num_edges, m.num_active);
}
bool ShapeOk(const pev::allocation_t& m) {
  return Sized(m.x, m.slots) && Sized(m.peer, m.num_edges) && Sized(m.owner, m.num_edges) &&
         Sized(m.applied, m.num_edges, m.slots);
}
bool ShapeOk(const pev::plan_t& m) {
  return Sized(m.x, m.stations, m.slots) && Sized(m.s, m.slots);
}
bool ShapeOk(const pev::benchmark_t& m) {
  return Sized(m.x_star, m.agents, m.slots) && Sized(m.lambda_star, m.slots);
}

}  // namespace pevsched
