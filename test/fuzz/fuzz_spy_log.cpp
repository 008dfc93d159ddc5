// pev-spy's table and --decode on arbitrary log bytes: every event counted, every message
// that decodes printable as JSON, no crash.
#include "fuzz_util.hpp"
#include "spy/channel_stats.hpp"
#include "spy/spy_types.hpp"
#include "transport/event_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string& path = fuzz::WriteScratch(data, size, ".lcmlog");
  LogReaderOptions options;
  options.resync = true;
  options.max_data_bytes = 4096;
  LogReader reader(path, options);
  ChannelStats stats;
  LogRecord r;
  int64_t events = 0;
  while (reader.Next(&r)) {
    ++events;
    stats.Add(r.channel, r.timestamp, r.data.data(), r.data.size(), r.oversized ? r.size : -1);
    nlohmann::json j;
    pev::header_t h;
    if (DecodeToJson(r.data.data(), r.data.size(), &j, &h))
      (void)j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    fuzz::Check(stats.tracked_fingerprints(r.channel) <= 8 + ChannelStats::kMaxUnknownHashes,
                "fingerprints per channel bounded");
  }
  int64_t msgs = 0;
  for (const ChannelRow& row : stats.Rows()) {
    fuzz::Check(row.undecodable >= 0 && row.undecodable <= row.msgs, "undecodable within msgs");
    msgs += row.msgs;
  }
  fuzz::Check(msgs == events, "every event in the table");
  (void)RowsToJson(stats.Rows()).dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
  (void)FormatTable(stats.Rows());
  return 0;
}
