#include "protocol/signal_record.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "protocol/message_checks.hpp"      // FitText

namespace pevsched {
namespace {

int8_t CodeOf(const std::string& name) {
  if (name == CapSourceName(CapSource::kEvent)) return pev::horizon_t::CAP_EVENT;
  if (name == CapSourceName(CapSource::kDefault)) return pev::horizon_t::CAP_DEFAULT;
  if (name == CapSourceName(CapSource::kSafe)) return pev::horizon_t::CAP_SAFE;
  if (name == "file") return pev::horizon_t::CAP_FILE;
  return -1;
}

void ClearRecord(pev::horizon_t* m) {
  m->signal_stale = 0;
  m->cap_source.clear();
  m->cap_event.clear();
  m->price_event.clear();
  m->signal_cap_kw.clear();
  m->grid_price.clear();
  m->num_events = 0;
  m->event_id.clear();
}

// The index of id in m's table, added on first use; -1 for "".
int16_t EventIndex(const std::string& id, std::map<std::string, int16_t>* seen, pev::horizon_t* m) {
  if (id.empty()) return -1;
  const auto [it, added] = seen->emplace(id, static_cast<int16_t>(m->event_id.size()));
  if (added) m->event_id.push_back(FitText(id));
  return it->second;
}

}  // namespace

const char* CapSourceCodeName(int8_t code) {
  switch (code) {
    case pev::horizon_t::CAP_FILE: return "file";
    case pev::horizon_t::CAP_EVENT: return CapSourceName(CapSource::kEvent);
    case pev::horizon_t::CAP_DEFAULT: return CapSourceName(CapSource::kDefault);
    case pev::horizon_t::CAP_SAFE: return CapSourceName(CapSource::kSafe);
    default: return "?";
  }
}

bool SetSignalRecord(const SignalRecord& r, pev::horizon_t* m) {
  ClearRecord(m);
  const size_t T = m->slots > 0 ? static_cast<size_t>(m->slots) : 0;
  if (r.cap_source.empty() && r.cap_event.empty() && r.price_event.empty()) {
    m->cap_source.assign(T, pev::horizon_t::CAP_FILE);
    m->cap_event.assign(T, -1);
    m->price_event.assign(T, -1);
    m->signal_cap_kw.assign(T, 0.0);
    m->grid_price.assign(T, 0.0);
    return true;
  }
  if (r.cap_source.size() != T || r.cap_event.size() != T || r.price_event.size() != T || r.cap_kw.size() != T ||
      r.price_per_kwh.size() != T)
    return false;
  std::map<std::string, int16_t> seen;
  for (size_t t = 0; t < T; ++t) {
    const int8_t code = CodeOf(r.cap_source[t]);
    if (code < 0) {
      ClearRecord(m);
      return false;
    }
    m->cap_source.push_back(code);
    m->cap_event.push_back(EventIndex(r.cap_event[t], &seen, m));
    m->price_event.push_back(EventIndex(r.price_event[t], &seen, m));
    m->signal_cap_kw.push_back(r.cap_kw[t]);
    m->grid_price.push_back(m->price_event.back() >= 0 ? r.price_per_kwh[t] : 0.0);
  }
  m->signal_stale = r.stale ? 1 : 0;
  m->num_events = static_cast<int16_t>(m->event_id.size());
  return true;
}

SignalRecord SignalRecordOf(const pev::horizon_t& m) {
  SignalRecord r;
  if (std::all_of(m.cap_source.begin(), m.cap_source.end(), [](int8_t c) { return c == pev::horizon_t::CAP_FILE; }))
    return r;
  r.stale = m.signal_stale != 0;
  auto id = [&](int16_t i) { return i >= 0 && i < m.num_events ? m.event_id[i] : std::string(); };
  for (size_t t = 0; t < m.cap_source.size(); ++t) {
    r.cap_source.push_back(CapSourceCodeName(m.cap_source[t]));
    r.cap_event.push_back(id(m.cap_event[t]));
    r.price_event.push_back(id(m.price_event[t]));
    r.cap_kw.push_back(m.signal_cap_kw[t]);
    r.price_per_kwh.push_back(m.price_event[t] >= 0 ? m.grid_price[t] : std::nan(""));
  }
  return r;
}

std::optional<SlotSignal> AnnouncedSignal(const pev::horizon_t& m) {
  SignalRecord r = SignalRecordOf(m);
  if (r.cap_source.empty()) return std::nullopt;
  SlotSignal s;
  s.stale = r.stale;
  for (int8_t code : m.cap_source)
    s.cap_source.push_back(code == pev::horizon_t::CAP_EVENT     ? CapSource::kEvent
                           : code == pev::horizon_t::CAP_DEFAULT ? CapSource::kDefault
                                                                 : CapSource::kSafe);
  s.cap_kw = std::move(r.cap_kw);
  s.price_per_kwh = std::move(r.price_per_kwh);
  s.cap_event = std::move(r.cap_event);
  s.price_event = std::move(r.price_event);
  return s;
}

}  // namespace pevsched
