#include "logger/rotating_log.hpp"

#include <ctime>
#include <filesystem>
#include <utility>


namespace pevsched::logger {
namespace {
// An event on disk: magic, event number, timestamp, channel length, data length, then both.
constexpr int64_t kEventHeaderBytes = 4 + 8 + 8 + 4 + 4;
}  // namespace

RotatingLog::RotatingLog(LogNamer namer, int64_t split_bytes)
    : namer_(std::move(namer)), split_bytes_(split_bytes) {}

bool RotatingLog::Open() { return OpenNext(); }

bool RotatingLog::OpenNext() {
  const std::optional<std::string> named = namer_.Next(std::time(nullptr), &error_);
  naming_failed_ = !named;
  if (!named) return false;
  const std::string& path = *named;
  // As lcm-logger: FILE may name a new directory (with -s, logs/%Y%m%d/...).
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  writer_ = std::make_unique<LogWriter>(
      path, namer_.append() ? LogWriter::Mode::kAppend : LogWriter::Mode::kTruncate);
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
  if (writer_ && split_bytes_ > 0 && bytes_ >= split_bytes_) {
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

std::string RotatingLog::directory() const {
  const std::filesystem::path p = files_.empty() ? std::filesystem::path() : std::filesystem::path(files_.back());
  return p.has_parent_path() ? p.parent_path().string() : ".";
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
