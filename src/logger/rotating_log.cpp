#include "logger/rotating_log.hpp"

#include <ctime>
#include <filesystem>
#include <utility>

#include "logger/path_pattern.hpp"

namespace pevsched::logger {
namespace {
// An event on disk: magic, event number, timestamp, channel length, data length, then both.
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;
}  // namespace

RotatingLog::RotatingLog(std::string pattern, int64_t rotate_bytes)
    : pattern_(std::move(pattern)), rotate_bytes_(rotate_bytes) {}

bool RotatingLog::Open() { return OpenNext(); }

bool RotatingLog::OpenNext() {
  const int n = static_cast<int>(files_.size());
  const std::string path = ExpandPathPattern(pattern_, std::time(nullptr), n);
  if (path.empty()) {
    error_ = "--out pattern '" + pattern_ + "' expands to nothing";
    return false;
  }
  // A pattern with a time field may name a new directory (logs/%Y%m%d/...).
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  writer_ = std::make_unique<LogWriter>(path);
  if (!writer_->good()) {
    error_ = writer_->error();
    writer_.reset();
    return false;
  }
  files_.push_back(path);
  bytes_ = 0;
  return true;
}

bool RotatingLog::Write(const std::string& channel, int64_t utime, const void* data,
                        size_t size) {
  // Rotate lazily, on the first event past the limit, so a run never ends with an empty file.
  if (writer_ && rotate_bytes_ > 0 && bytes_ >= rotate_bytes_) {
    if (!writer_->Close()) {
      error_ = writer_->error();
      return false;
    }
    writer_.reset();
  }
  if (!writer_ && !OpenNext()) return false;
  if (!writer_->Write(channel, utime, data, size)) {
    error_ = writer_->error();
    return false;
  }
  bytes_ += kEventHeaderBytes + static_cast<int64_t>(channel.size() + size);
  return true;
}

bool RotatingLog::Flush() {
  if (writer_ && !writer_->Flush()) {
    error_ = writer_->error();
    return false;
  }
  return true;
}

bool RotatingLog::Close() {
  if (!writer_) return true;
  const bool ok = writer_->Close();
  if (!ok) error_ = writer_->error();
  writer_.reset();
  return ok;
}

}  // namespace pevsched::logger
