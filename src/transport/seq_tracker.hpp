#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <unordered_map>

namespace pevsched {

// Duplicate detection over sequence numbers per (channel, sender): a sequence number already
// seen, or older than the last 64 of that sender on that channel, is a duplicate. Used on
// header.seq (the logger's gap count) and on the auth trailer's seq (replay rejection); the
// window tolerates the reordering of datagrams that took different paths.
class SeqTracker {
 public:
  bool Accept(const std::string& channel, int32_t sender, int64_t seq);  // false: duplicate
  void Clear() { windows_.clear(); }
  int64_t missing() const;  // sequence numbers below the highest seen that never arrived

 private:
  struct Window {
    int64_t max_seq = -1;
    uint64_t seen = 0;  // bit d: max_seq - d was seen
    int64_t accepted = 0;
  };
  // By channel, then sender: a message's lookup compares its channel without building a key.
  std::map<std::string, std::unordered_map<int32_t, Window>, std::less<>> windows_;
};

}  // namespace pevsched
