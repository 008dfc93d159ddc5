#include "transport/log_bus.hpp"

#include <chrono>
#include <exception>
#include <utility>

namespace pevsched {
namespace {
int64_t NowMicros() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}
}  // namespace

LogBus::LogBus(const std::string& path, Mode mode, LogBusOptions options)
    : mode_(mode), options_(options) {
  if (mode_ == Mode::kRead) {
    reader_ = std::make_unique<LogReader>(path, LogReaderOptions{options_.resync});
  } else {
    writer_ = std::make_unique<LogWriter>(path);
  }
}

LogBus::~LogBus() = default;

bool LogBus::good() const { return reader_ ? reader_->good() : writer_->good(); }
const std::string& LogBus::error() const { return reader_ ? reader_->error() : writer_->error(); }
bool LogBus::damaged() const { return reader_ && reader_->damaged(); }
bool LogBus::at_end() const { return !reader_ || reader_->at_end(); }
int64_t LogBus::events_read() const { return reader_ ? reader_->events_read() : 0; }
bool LogBus::Close() { return writer_ ? writer_->Close() : true; }

bool LogBus::Publish(const std::string& channel, const void* data, size_t size) {
  const int64_t now = NowMicros();
  if (writer_ && !writer_->Write(channel, now, data, size)) return false;
  if (options_.loopback) {
    const auto* bytes = static_cast<const uint8_t*>(data);
    loopback_.push_back({channel, now, std::vector<uint8_t>(bytes, bytes + size)});
  }
  return true;
}

void LogBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  subscriptions_.push_back({std::regex(channel_regex, std::regex::ECMAScript), std::move(handler)});
}

int LogBus::Deliver(const ReceivedMessage& msg, std::exception_ptr* first) {
  int matched = 0;
  // By index, and a deque: a handler may subscribe without invalidating the one running.
  for (size_t i = 0; i < subscriptions_.size(); ++i) {
    if (!std::regex_match(msg.channel, subscriptions_[i].regex)) continue;
    ++matched;
    try {
      subscriptions_[i].handler(msg);
    } catch (...) {
      if (!*first) *first = std::current_exception();
    }
  }
  return matched;
}

int LogBus::Handle(int /*timeout_ms*/) {
  std::exception_ptr first;
  int delivered = 0;
  // Only what is queued now: messages published by these handlers wait for the next call.
  std::deque<Pending> batch;
  batch.swap(loopback_);
  while (!batch.empty() && !first) {
    const Pending p = std::move(batch.front());
    batch.pop_front();
    if (Deliver({p.channel, p.utime, p.data.data(), p.data.size()}, &first) > 0) ++delivered;
  }
  // Undelivered loopback messages (after an exception) go back in front, in order.
  loopback_.insert(loopback_.begin(), std::make_move_iterator(batch.begin()),
                   std::make_move_iterator(batch.end()));
  LogRecord rec;
  int from_log = 0;
  while (reader_ && !first && from_log < options_.max_per_handle && reader_->Next(&rec)) {
    if (Deliver({rec.channel, rec.timestamp, rec.data.data(), rec.data.size()}, &first) == 0)
      continue;
    ++from_log;
  }
  if (first) std::rethrow_exception(first);
  return delivered + from_log;
}

}  // namespace pevsched
