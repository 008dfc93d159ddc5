#pragma once
// What a receiver checks before a message may move anything (DESIGN §5): right fleet and
// horizon, a known sender, a current iteration, finite numbers, no duplicate. Whatever fails
// is dropped and counted, by reason.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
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

namespace pevsched {

enum class DropReason {
  kNone,  // accepted
  kUndecodable,
  kForeignFleet,
  kForeignHorizon,
  kUnknownSender,
  kStaleIteration,
  kNonFinite,
  kDuplicate,
  kBadShape,      // decodes, but its sizes disagree with the horizon (slots, stations)
  kInjectedLoss,  // dropped on purpose by the seeded loss model (--loss)
  kOwnMessage,    // our own, heard back on a group we joined (not a fault: not in total())
  kRepeat,        // a message already held, sent again (new seq) by a waiting sender (not a fault)
  kCount,         // the number of reasons above, for tables
};
std::string_view ToString(DropReason reason);  // "undecodable", "foreign_fleet", ...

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

struct DropCounters {
  std::array<int64_t, static_cast<size_t>(DropReason::kCount)> counts{};

  void Add(DropReason reason);  // kNone is not a drop and is ignored
  int64_t Get(DropReason reason) const { return counts[static_cast<size_t>(reason)]; }
  int64_t total() const;  // every reason but kOwnMessage and kRepeat
  DropCounters& operator+=(const DropCounters& other);
  // {"undecodable": n, "foreign_fleet": n, ...}: every reason, or only those that occurred.
  std::map<std::string, int64_t> ToMap(bool nonzero_only = false) const;
};

// Duplicate detection over header.seq per (channel, sender): a sequence number already seen,
// or older than the last 64 of that sender, is a duplicate.
class SeqTracker {
 public:
  bool Accept(const std::string& channel, const pev::header_t& header);  // false: duplicate
  int64_t missing() const;  // sequence numbers below the highest seen that never arrived

 private:
  struct Window {
    int64_t max_seq = -1;
    uint64_t seen = 0;  // bit d: max_seq - d was seen
    int64_t accepted = 0;
  };
  std::map<std::pair<std::string, int32_t>, Window> windows_;
};

}  // namespace pevsched
