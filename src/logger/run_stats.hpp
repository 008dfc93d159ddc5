#pragma once
// What pev-logger counts: messages and bytes per channel, and gaps in the header sequence
// numbers of our types, per (channel, sender).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "logger/message_header.hpp"
#include "protocol/message_checks.hpp"

namespace pevsched::logger {

struct ChannelStats {
  int64_t messages = 0;
  int64_t bytes = 0;     // payload bytes
  int64_t tracked = 0;   // messages of our types, whose seq was checked
  SeqTracker seq;        // sequence numbers from 0 per sender (header_t's contract)
  int64_t duplicates = 0;
};

class RunStats {
 public:
  void Add(const std::string& channel, const void* data, size_t size);
  int64_t messages() const;
  int64_t bytes() const;
  int64_t seq_gaps() const;
  int64_t duplicates() const;
  const std::map<std::string, ChannelStats>& channels() const { return channels_; }

  // The run summary; the caller adds what the recorder knows (files, drops, time).
  nlohmann::json ToJson() const;

 private:
  std::map<std::string, ChannelStats> channels_;
};

}  // namespace pevsched::logger
