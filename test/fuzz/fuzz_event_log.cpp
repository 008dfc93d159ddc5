// The event-log reader on arbitrary file bytes, strict and with resync: it must stop or skip,
// never crash, never return an event that does not fit the file, and account for every byte.
#include "fuzz_util.hpp"
#include "transport/event_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string& path = fuzz::WriteScratch(data, size, ".lcmlog");
  for (const bool resync : {false, true}) {
    LogReaderOptions options;
    options.resync = resync;
    options.max_data_bytes = 1024;  // small, so the oversized path is reached too
    LogReader reader(path, options);
    fuzz::Check(reader.good(), "the scratch file opens");
    LogRecord r;
    int64_t framed = 0;
    while (reader.Next(&r)) {
      fuzz::Check(r.offset >= 0 && r.offset < static_cast<int64_t>(size), "event inside the file");
      fuzz::Check(!r.channel.empty() && r.channel.size() <= 999, "channel length");
      fuzz::Check(r.oversized ? r.size > options.max_data_bytes && r.data.size() <= 8
                              : static_cast<int64_t>(r.data.size()) == r.size,
                  "payload as framed");
      framed += 28 + static_cast<int64_t>(r.channel.size()) + r.size;
    }
    fuzz::Check(framed + reader.skipped_bytes() <= static_cast<int64_t>(size), "no byte counted twice");
    if (!reader.damaged()) fuzz::Check(framed == static_cast<int64_t>(size), "an undamaged log is all events");
  }
  return 0;
}
