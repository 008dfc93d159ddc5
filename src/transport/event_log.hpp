#pragma once
// Standard LCM event logs (the format of lcm-logger, lcm-logplayer and lcm::LogFile), read
// defensively: a truncated or corrupt log is read up to the damage, which is reported, never a
// crash. Each event's framing is checked before lcm::LogFile reads it, because 1.3.1's reader
// trusts the length fields (it allocates whatever they say) and silently skips to the next
// magic number after garbage.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace lcm {
class LogFile;
}

namespace pevsched {

struct LogRecord {
  int64_t eventnum = 0;
  int64_t timestamp = 0;  // microseconds since the epoch, as the recorder stamped it
  std::string channel;
  std::vector<uint8_t> data;
  int64_t offset = 0;  // byte offset of the event in the file
  // The event's payload was larger than LogReaderOptions::max_data_bytes: `data` holds only
  // its first 8 bytes (the fingerprint, for the tools' tables) and `size` the real length.
  bool oversized = false;
  int64_t size = 0;  // the payload's length in the file (data.size() unless oversized)
};

// Above any message the fleet sends (a default fleet's largest is ~31 KB) and equal to the
// codec's kMaxMessageBytes: a bigger event is skipped, not read into memory.
inline constexpr int64_t kMaxEventDataBytes = int64_t{1} << 28;

struct LogReaderOptions {
  // false: stop at the first damage. true: skip to the next well-framed event and go on.
  // An event whose framed end is not followed by another event (or the end of the file) is
  // treated as damaged too: garbage may have been inserted inside it. The format has no
  // checksum, so damage that keeps every length intact is not detectable here.
  bool resync = false;
  // Payloads above this are not read (LogRecord::oversized): a corrupt or hostile length must
  // not make a reader allocate gigabytes, even when the file really is that long (sparse).
  int64_t max_data_bytes = kMaxEventDataBytes;
};

class LogReader {
 public:
  explicit LogReader(const std::string& path, LogReaderOptions options = {});
  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  bool good() const { return f_ != nullptr; }  // the file could be opened
  // The next intact event; false at the end, or at damage unless resync is on.
  bool Next(LogRecord* out);
  bool at_end() const { return stopped_; }
  bool damaged() const { return damage_count_ > 0; }
  // Why the file could not be opened, or a description of the first damage; empty if neither.
  const std::string& error() const { return error_; }
  int64_t damage_count() const { return damage_count_; }  // damaged regions met so far
  int64_t skipped_bytes() const { return skipped_bytes_; }
  int64_t events_read() const { return events_read_; }
  int64_t oversized_events() const { return oversized_events_; }
  int64_t file_size() const { return size_; }

 private:
  enum class Frame { kOk, kEnd, kDamaged };
  Frame CheckFrameAt(int64_t pos, int64_t* end, std::string* why);
  bool ReadAt(int64_t pos, void* buf, size_t n);
  bool Resync(int64_t damaged_at);
  bool OnDamage(const std::string& why);  // true if reading may go on

  LogReaderOptions options_;
  std::unique_ptr<lcm::LogFile> log_;
  FILE* f_ = nullptr;
  int64_t size_ = 0;
  int64_t pos_ = 0;
  bool stopped_ = false;
  std::string error_;
  int64_t damage_count_ = 0;
  int64_t skipped_bytes_ = 0;
  int64_t events_read_ = 0;
  int64_t oversized_events_ = 0;
};

class LogWriter {
 public:
  enum class Mode { kTruncate, kAppend };
  explicit LogWriter(const std::string& path, Mode mode = Mode::kTruncate);  // creates if missing
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  bool good() const { return log_ != nullptr; }
  const std::string& error() const { return error_; }
  // Channel names must be 1..999 bytes (what LCM readers accept).
  bool Write(const std::string& channel, int64_t timestamp_us, const void* data, size_t size);
  bool Flush();  // after this, readers see every event written so far
  bool Close();  // flush, fsync, close; idempotent
  int64_t events_written() const { return events_written_; }

 private:
  bool Fail(const std::string& what);
  std::unique_ptr<lcm::LogFile> log_;
  std::string path_;
  std::string error_;
  int64_t events_written_ = 0;
};

}  // namespace pevsched
