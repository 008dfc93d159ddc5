#include "transport/message_checks.hpp"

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
bool ValuesOk(const pev::horizon_t& m) {
  return Power(m.available_kw) && (m.start == 0 || m.start == 1) && AllIn(m.present, 0, 1);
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

std::string_view ToString(DropReason reason) {
  switch (reason) {
    case DropReason::kNone: return "none";
    case DropReason::kUndecodable: return "undecodable";
    case DropReason::kForeignFleet: return "foreign_fleet";
    case DropReason::kForeignHorizon: return "foreign_horizon";
    case DropReason::kUnknownSender: return "unknown_sender";
    case DropReason::kStaleIteration: return "stale_iteration";
    case DropReason::kNonFinite: return "non_finite";
    case DropReason::kDuplicate: return "duplicate";
    case DropReason::kBadShape: return "bad_shape";
    case DropReason::kInjectedLoss: return "injected_loss";
    case DropReason::kOwnMessage: return "own_message";
    case DropReason::kBadMac: return "bad_mac";
    case DropReason::kUnauthorisedSender: return "unauthorised_sender";
    case DropReason::kReplayed: return "replayed";
    case DropReason::kUnknownRun: return "unknown_run";
    case DropReason::kOutOfRange: return "out_of_range";
    case DropReason::kRevoked: return "revoked";
    case DropReason::kRepeat: return "repeat";
    case DropReason::kCount: break;
  }
  return "unknown";
}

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
bool AllFinite(const pev::horizon_t& m) { return Finite(m.available_kw); }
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
  return Sized(m.available_kw, m.slots) && Sized(m.present, m.stations);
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

void DropCounters::Add(DropReason reason) {
  if (reason != DropReason::kNone && reason != DropReason::kCount) ++counts[static_cast<size_t>(reason)];
}

int64_t DropCounters::total() const {
  int64_t n = 0;
  for (size_t r = 1; r < counts.size(); ++r)
    if (IsFault(static_cast<DropReason>(r))) n += counts[r];
  return n;
}

DropCounters& DropCounters::operator+=(const DropCounters& o) {
  for (size_t r = 0; r < counts.size(); ++r) counts[r] += o.counts[r];
  return *this;
}

std::map<std::string, int64_t> DropCounters::ToMap(bool nonzero_only) const {
  std::map<std::string, int64_t> out;
  for (size_t r = 1; r < counts.size(); ++r)
    if (!nonzero_only || counts[r] != 0) out.emplace(ToString(static_cast<DropReason>(r)), counts[r]);
  return out;
}

bool SeqTracker::Accept(const std::string& channel, int32_t sender, int64_t seq) {
  if (seq < 0) return false;
  auto by_channel = windows_.find(channel);
  if (by_channel == windows_.end()) by_channel = windows_.emplace(channel, std::unordered_map<int32_t, Window>{}).first;
  Window& w = by_channel->second[sender];
  if (seq > w.max_seq) {
    // Unsigned: seq - max_seq overflows int64 for seq = INT64_MAX after max_seq = -1.
    const uint64_t shift = static_cast<uint64_t>(seq) - static_cast<uint64_t>(w.max_seq);
    w.seen = (shift >= 64 ? 0 : w.seen << shift) | 1u;
    w.max_seq = seq;
  } else {
    const int64_t age = w.max_seq - seq;
    if (age >= 64 || (w.seen >> age) & 1u) return false;
    w.seen |= uint64_t{1} << age;
  }
  ++w.accepted;
  return true;
}

int64_t SeqTracker::missing() const {
  // max_seq - accepted + 1 cannot overflow (accepted >= 1); the sum saturates, since a hostile
  // sender can claim seq = INT64_MAX.
  int64_t n = 0;
  for (const auto& [channel, senders] : windows_)
    for (const auto& [sender, w] : senders) {
      const int64_t gap = w.max_seq - w.accepted + 1;
      n = gap > std::numeric_limits<int64_t>::max() - n ? std::numeric_limits<int64_t>::max() : n + gap;
    }
  return n;
}

}  // namespace pevsched
