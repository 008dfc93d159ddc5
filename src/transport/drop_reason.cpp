#include "transport/drop_reason.hpp"

namespace pevsched {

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

}  // namespace pevsched
