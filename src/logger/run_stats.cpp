#include "logger/run_stats.hpp"

#include "logger/message_header.hpp"

namespace pevsched::logger {

void RunStats::Add(const std::string& channel, const void* data, size_t size) {
  ChannelStats& c = channels_[channel];
  ++c.messages;
  c.bytes += static_cast<int64_t>(size);
  if (const auto header = PeekHeader(data, size)) {
    ++c.tracked;
    if (!AcceptSeq(c.seq, channel, *header)) ++c.duplicates;
  }
}

int64_t RunStats::messages() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.messages;
  return n;
}

int64_t RunStats::bytes() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.bytes;
  return n;
}

int64_t RunStats::seq_gaps() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.seq.missing();
  return n;
}

int64_t RunStats::duplicates() const {
  int64_t n = 0;
  for (const auto& [name, c] : channels_) n += c.duplicates;
  return n;
}

nlohmann::json RunStats::ToJson() const {
  nlohmann::json channels = nlohmann::json::object();
  for (const auto& [name, c] : channels_) {
    channels[name] = {{"messages", c.messages},     {"bytes", c.bytes},
                      {"tracked", c.tracked},       {"seq_gaps", c.seq.missing()},
                      {"duplicates", c.duplicates}};
  }
  return {{"messages", messages()}, {"bytes", bytes()},           {"seq_gaps", seq_gaps()},
          {"duplicates", duplicates()}, {"channels", channels}};
}

}  // namespace pevsched::logger
