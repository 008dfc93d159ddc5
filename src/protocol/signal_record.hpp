#pragma once
// horizon_t's signal record (msgs/horizon_t.lcm; docs/openadr.md "The signal path"): per slot where
// P(t) came from as a CAP_* code, and the events that set its cap and its grid price as indices
// into one short table of event ids, so a log says which signal each slot used without a string
// per slot. The horizon keeps the record by name (FleetHorizon); this is the one translation
// between the names and the message, both ways; and the one way back from an announcement to
// the signal on its slots, which every station plans with
// (docs/openadr.md "One signal per horizon").
#include <optional>
#include <string>
#include <vector>

#include "grid_signal/signal_schedule.hpp"

#include "pev/horizon_t.hpp"

namespace pevsched {

struct SignalRecord {
  bool stale = false;
  // Per slot: "event", "default", "safe" (grid_signal's CapSourceName), or "file"; all three
  // empty mean grid.signals: file.
  std::vector<std::string> cap_source;
  std::vector<std::string> cap_event, price_event;  // event ids, "" for none
  // Per slot the signalled cap (kW, before any reservation) and the grid price per kWh (NaN:
  // none in the slot), as the grid read them. Empty with grid.signals: file.
  std::vector<double> cap_kw, price_per_kwh;
};

// Fills m's signal fields for m->slots slots. An empty record is grid.signals: file (every slot
// CAP_FILE, no event, caps and prices 0). A price is sent only where an event set it. An event id longer than kMaxTextBytes is cut as FitText cuts (every
// receiver would drop the announcement otherwise). False, m's signal fields empty, if the
// record's sizes are not m->slots or a source is no known name.
bool SetSignalRecord(const SignalRecord& record, pev::horizon_t* m);

// The record back by name from a message that passed ShapeOk and ValuesOk.
SignalRecord SignalRecordOf(const pev::horizon_t& m);

// The signal on the announced horizon's slots as the grid read it (ExpandSignal's result), from
// a message that passed ShapeOk and ValuesOk; nullopt with grid.signals: file.
std::optional<SlotSignal> AnnouncedSignal(const pev::horizon_t& m);

// The name of a CAP_* code ("file", "event", "default", "safe"; "?" for no code).
const char* CapSourceCodeName(int8_t code);

}  // namespace pevsched
