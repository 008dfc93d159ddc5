#pragma once
// What a receiver checks before a message may move anything (docs/design.md §6.2): right fleet and
// horizon, a known sender, a current iteration, finite numbers, no duplicate. Whatever fails
// is dropped and counted, by reason.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/header_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"

#include "transport/drop_reason.hpp"
#include "transport/seq_tracker.hpp"

namespace pevsched {

struct HeaderFilter {
  int64_t fleet_id = 0;
  int64_t horizon_id = 0;
  int32_t sender_min = 0;  // known senders: [sender_min, sender_max] and extra_senders
  int32_t sender_max = -1;
  std::vector<int32_t> extra_senders;  // e.g. the benchmark, -2
  int32_t min_iteration = 0;           // below this a message is stale
};
// Checked in the order fleet, horizon, sender, iteration.
DropReason CheckHeader(const pev::header_t& header, const HeaderFilter& filter);

// Every double (scalars and arrays) is finite. When a .lcm file gains a double field, add it.
bool AllFinite(const pev::header_t& m);
bool AllFinite(const pev::horizon_t& m);
bool AllFinite(const pev::agent_problem_t& m);
bool AllFinite(const pev::gradient_t& m);
bool AllFinite(const pev::flux_t& m);
bool AllFinite(const pev::allocation_t& m);
bool AllFinite(const pev::plan_t& m);
bool AllFinite(const pev::benchmark_t& m);

// Physical ranges, enums and text, none of which depends on the horizon: every power (kW) within
// ±kMaxPowerKw, every int8 flag one of its constants, every string valid UTF-8 of at most
// kMaxTextBytes. A message failing them is dropped as out_of_range.
inline constexpr double kMaxPowerKw = 1e6;  // 1 GW: above any feeder a fleet could sit on
inline constexpr size_t kMaxTextBytes = 256;
bool Utf8Valid(std::string_view text);
// text itself if it fits in kMaxTextBytes, else cut at a UTF-8 character boundary with "..."
// (longer text would be dropped by every receiver as out_of_range).
std::string FitText(const std::string& text);
bool ValuesOk(const pev::header_t& m);
bool ValuesOk(const pev::horizon_t& m);
bool ValuesOk(const pev::agent_problem_t& m);
bool ValuesOk(const pev::gradient_t& m);
bool ValuesOk(const pev::flux_t& m);
bool ValuesOk(const pev::allocation_t& m);
bool ValuesOk(const pev::plan_t& m);
bool ValuesOk(const pev::benchmark_t& m);

// Array sizes agree with their length fields (which are >= 0). lcm-gen's encoder trusts the
// length fields and would read past a short vector, so PublishMessage refuses such a message.
bool ShapeOk(const pev::header_t& m);
bool ShapeOk(const pev::horizon_t& m);
bool ShapeOk(const pev::agent_problem_t& m);
bool ShapeOk(const pev::gradient_t& m);
bool ShapeOk(const pev::flux_t& m);
bool ShapeOk(const pev::allocation_t& m);
bool ShapeOk(const pev::plan_t& m);
bool ShapeOk(const pev::benchmark_t& m);

// header_t's (sender, seq) through the tracker: the logger's gap count.
inline bool AcceptSeq(SeqTracker& tracker, const std::string& channel, const pev::header_t& header) {
  return tracker.Accept(channel, header.sender_id, header.seq);
}

}  // namespace pevsched
