#include "protocol/signal_record.hpp"

#include <algorithm>
#include <map>

#include "grid_signal/signal_schedule.hpp"  // CapSourceName: the record's names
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
    return true;
  }
  if (r.cap_source.size() != T || r.cap_event.size() != T || r.price_event.size() != T) return false;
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
  }
  return r;
}

}  // namespace pevsched
