#pragma once
// A LogWriter that starts a new file once the current one exceeds a size (lcm-logger's
// --split-mb), each file named by a LogNamer. Every file is a complete standard LCM event log:
// events are never split, the old file is closed (flushed and fsynced) before the next opens.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "logger/log_naming.hpp"
#include "transport/event_log.hpp"

namespace pevsched::logger {

class RotatingLog {
 public:
  // split_bytes 0: never split.
  RotatingLog(LogNamer namer, int64_t split_bytes);
  // Opens the first file, so a bad or existing path fails before recording starts.
  bool Open();
  bool Write(const std::string& channel, int64_t utime, const void* data, size_t size);
  bool Flush();
  bool Close();
  const std::string& error() const { return error_; }
  // The last failure was the name (an existing file refused, FILE formatting to nothing): a
  // bad command line, not a failing disk.
  bool naming_failed() const { return naming_failed_; }
  const std::vector<std::string>& files() const { return files_; }
  // The directory the files go to (for --disk-quota).
  std::string directory() const;

 private:
  bool OpenNext();
  LogNamer namer_;
  int64_t split_bytes_;
  std::unique_ptr<LogWriter> writer_;
  int64_t bytes_ = 0;  // in the current file
  std::vector<std::string> files_;
  std::string error_;
  bool naming_failed_ = false;
};

}  // namespace pevsched::logger
