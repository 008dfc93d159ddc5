#pragma once
// Why a received message was dropped, and the counters every receiver keeps by reason.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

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
  // Authentication (AuthBus, docs/security.md "Security"): checked before anything is decoded or stored.
  kBadMac,              // no trailer, or its MAC is not the claimed sender's
  kUnauthorisedSender,  // the sender may not speak on this channel, or claims another's id
  kReplayed,            // another run's nonce, or a sequence number already seen or too old
  kUnknownRun,          // a genuine message heard before the grid's (start-up; not in total())
  kOutOfRange,          // a number outside its physical range, or a string that is not valid
  kRevoked,             // a sender the grid has revoked, or a key file of another epoch
  kCount,               // the number of reasons above, for tables
};
std::string_view ToString(DropReason reason);  // "undecodable", "foreign_fleet", ...
// Whether a drop says something is wrong: not our own message heard back, nor a repeat of one
// we hold, nor a genuine one that arrived before this process knew the run (a start-up race,
// answered by the retries).
inline bool IsFault(DropReason r) {
  return r != DropReason::kNone && r != DropReason::kOwnMessage && r != DropReason::kRepeat &&
         r != DropReason::kUnknownRun && r != DropReason::kCount;
}

struct DropCounters {
  std::array<int64_t, static_cast<size_t>(DropReason::kCount)> counts{};

  void Add(DropReason reason);  // kNone is not a drop and is ignored
  int64_t Get(DropReason reason) const { return counts[static_cast<size_t>(reason)]; }
  int64_t total() const;  // the faults (IsFault)
  DropCounters& operator+=(const DropCounters& other);
  // {"undecodable": n, "foreign_fleet": n, ...}: every reason, or only those that occurred.
  std::map<std::string, int64_t> ToMap(bool nonzero_only = false) const;
};

}  // namespace pevsched
