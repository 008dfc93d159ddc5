#include "transport/seq_tracker.hpp"

#include <limits>

namespace pevsched {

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
