#include "transport/event_log.hpp"

#include <lcm/lcm-cpp.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace pevsched {
namespace {

constexpr uint8_t kMagic[4] = {0xED, 0xA1, 0xDA, 0x01};
constexpr int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;
constexpr int32_t kMaxChannelBytes = 999;  // lcm_eventlog_read_next_event's own limit

int32_t BigEndian32(const uint8_t* p) {
  return static_cast<int32_t>((uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
                              (uint32_t{p[2]} << 8) | uint32_t{p[3]});
}

int64_t BigEndian64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}

std::string At(int64_t pos) { return " at byte " + std::to_string(pos); }

}  // namespace

LogReader::LogReader(const std::string& path, LogReaderOptions options) : options_(options) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error_ = path + ": " + std::strerror(errno);
    stopped_ = true;
    return;
  }
  log_ = std::make_unique<lcm::LogFile>(path, "r");
  if (!log_->good()) {
    error_ = path + ": cannot open for reading";
    log_.reset();
    stopped_ = true;
    return;
  }
  f_ = log_->getFilePtr();
  size_ = static_cast<int64_t>(st.st_size);
}

LogReader::~LogReader() = default;

bool LogReader::ReadAt(int64_t pos, void* buf, size_t n) {
  return fseeko(f_, pos, SEEK_SET) == 0 && fread(buf, 1, n, f_) == n;
}

LogReader::Frame LogReader::CheckFrameAt(int64_t pos, int64_t* end, std::string* why) {
  if (pos == size_) return Frame::kEnd;
  uint8_t h[kHeaderBytes];
  if (size_ - pos < kHeaderBytes) {
    *why = "truncated event header" + At(pos) + " (" + std::to_string(size_ - pos) + " bytes)";
    return Frame::kDamaged;
  }
  if (!ReadAt(pos, h, sizeof h)) {
    *why = "read error" + At(pos);
    return Frame::kDamaged;
  }
  if (std::memcmp(h, kMagic, 4) != 0) {
    *why = "no event header" + At(pos);
    return Frame::kDamaged;
  }
  const int32_t channel_len = BigEndian32(h + 20);
  const int32_t data_len = BigEndian32(h + 24);
  if (channel_len < 1 || channel_len > kMaxChannelBytes || data_len < 0) {
    *why = "implausible lengths (channel " + std::to_string(channel_len) + ", data " +
           std::to_string(data_len) + ")" + At(pos);
    return Frame::kDamaged;
  }
  *end = pos + kHeaderBytes + channel_len + data_len;
  if (*end > size_) {
    *why = "truncated event" + At(pos) + ": " + std::to_string(*end - pos) + " bytes, " +
           std::to_string(size_ - pos) + " left";
    return Frame::kDamaged;
  }
  // What follows must be the next event (or the start of one cut off by truncation).
  const auto tail = static_cast<size_t>(std::min<int64_t>(4, size_ - *end));
  uint8_t next[4];
  if (tail > 0 && (!ReadAt(*end, next, tail) || std::memcmp(next, kMagic, tail) != 0)) {
    *why = "event" + At(pos) + " is not followed by an event header" + At(*end);
    return Frame::kDamaged;
  }
  return Frame::kOk;
}

bool LogReader::OnDamage(const std::string& why) {
  if (error_.empty()) error_ = why;
  ++damage_count_;
  if (options_.resync && Resync(pos_)) return true;
  if (!options_.resync) skipped_bytes_ += size_ - pos_;
  stopped_ = true;
  return false;
}

// Scans for the next magic number that starts a well-framed event.
bool LogReader::Resync(int64_t damaged_at) {
  std::vector<uint8_t> buf(1 << 16);
  int64_t at = damaged_at + 1;
  while (at + 4 <= size_) {
    const auto n = static_cast<size_t>(std::min<int64_t>(buf.size(), size_ - at));
    if (!ReadAt(at, buf.data(), n)) break;
    for (size_t i = 0; i + 4 <= n; ++i) {
      if (std::memcmp(&buf[i], kMagic, 4) != 0) continue;
      const int64_t candidate = at + static_cast<int64_t>(i);
      int64_t end = 0;
      std::string why;
      if (CheckFrameAt(candidate, &end, &why) == Frame::kOk) {
        skipped_bytes_ += candidate - damaged_at;
        pos_ = candidate;
        return true;
      }
    }
    at += static_cast<int64_t>(n) - 3;  // overlap: a magic number may straddle two chunks
  }
  skipped_bytes_ += size_ - damaged_at;
  pos_ = size_;
  return false;
}

bool LogReader::Next(LogRecord* out) {
  while (!stopped_) {
    int64_t end = 0;
    std::string why;
    const Frame frame = CheckFrameAt(pos_, &end, &why);
    if (frame == Frame::kEnd) {
      stopped_ = true;
      break;
    }
    if (frame == Frame::kDamaged) {
      OnDamage(why);
      continue;
    }
    // Read the event ourselves, straight into *out: lcm::LogFile would malloc the payload and
    // we would copy it again (two payload-sized buffers per event).
    uint8_t h[kHeaderBytes];
    const int32_t channel_len = ReadAt(pos_, h, sizeof h) ? BigEndian32(h + 20) : 0;
    const int64_t data_len = BigEndian32(h + 24);
    out->oversized = data_len > options_.max_data_bytes;
    const int64_t keep = out->oversized ? std::min<int64_t>(8, data_len) : data_len;
    out->channel.resize(static_cast<size_t>(channel_len));
    out->data.resize(static_cast<size_t>(keep));
    if (channel_len < 1 || fread(out->channel.data(), 1, out->channel.size(), f_) != out->channel.size() ||
        fread(out->data.data(), 1, out->data.size(), f_) != out->data.size()) {
      OnDamage("read error in the event" + At(pos_));
      continue;
    }
    out->eventnum = BigEndian64(h + 4);
    out->timestamp = BigEndian64(h + 12);
    out->size = data_len;
    out->offset = pos_;
    pos_ = end;
    if (out->oversized) ++oversized_events_;
    ++events_read_;
    return true;
  }
  return false;
}

LogWriter::LogWriter(const std::string& path, Mode mode) : path_(path) {
  log_ = std::make_unique<lcm::LogFile>(path, mode == Mode::kAppend ? "a" : "w");
  if (!log_->good()) {
    error_ = path + ": " + std::strerror(errno);
    log_.reset();
  }
}

LogWriter::~LogWriter() { Close(); }

bool LogWriter::Fail(const std::string& what) {
  if (error_.empty()) error_ = path_ + ": " + what + ": " + std::strerror(errno);
  return false;
}

bool LogWriter::Write(const std::string& channel, int64_t timestamp_us, const void* data,
                      size_t size) {
  if (!log_) return false;
  if (channel.empty() || channel.size() > static_cast<size_t>(kMaxChannelBytes) ||
      size > 0x7fffffffu) {
    if (error_.empty()) error_ = "event not writable (channel '" + channel + "')";
    return false;
  }
  lcm::LogEvent ev{};
  ev.timestamp = timestamp_us;
  ev.channel = channel;
  ev.datalen = static_cast<int32_t>(size);
  ev.data = const_cast<void*>(data);  // LogFile only reads it
  if (log_->writeEvent(&ev) != 0) return Fail("write");
  ++events_written_;
  return true;
}

bool LogWriter::Flush() {
  if (!log_) return false;
  return std::fflush(log_->getFilePtr()) == 0 || Fail("flush");
}

bool LogWriter::Close() {
  if (!log_) return error_.empty();
  FILE* f = log_->getFilePtr();
  bool ok = std::fflush(f) == 0 || Fail("flush");
  // EINVAL: not a regular file (e.g. /dev/null), nothing to make durable.
  ok = (::fsync(::fileno(f)) == 0 || errno == EINVAL || Fail("fsync")) && ok;
  log_.reset();  // fclose
  return ok;
}

}  // namespace pevsched
