#pragma once
// A LogWriter that starts a new file once the current one exceeds a size. Every file is a
// complete standard LCM event log: events are never split, the old file is closed (flushed and
// fsynced) before the next one opens.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "transport/event_log.hpp"

namespace pevsched::logger {

class RotatingLog {
 public:
  // rotate_bytes 0: never rotate.
  RotatingLog(std::string pattern, int64_t rotate_bytes);
  // Opens the first file, so a bad path fails before recording starts.
  bool Open();
  bool Write(const std::string& channel, int64_t utime, const void* data, size_t size);
  bool Flush();
  bool Close();
  const std::string& error() const { return error_; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  bool OpenNext();
  std::string pattern_;
  int64_t rotate_bytes_;
  std::unique_ptr<LogWriter> writer_;
  int64_t bytes_ = 0;  // in the current file
  std::vector<std::string> files_;
  std::string error_;
};

}  // namespace pevsched::logger
