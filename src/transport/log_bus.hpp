#pragma once
// Bus backed by an LCM event log, for running services and tools offline.
//   Read mode: Handle() delivers the log's next events to matching subscribers, as fast as
//   asked (no real-time pacing). Damage is read up to, then reported by damaged()/error().
//   Write mode: Publish() appends an event stamped with the wall clock.
// In both modes a published message also reaches this bus's own subscribers at the next
// Handle() (before any further log event), as LCM delivers a process's own messages to it.
#include <cstdint>
#include <deque>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "transport/bus.hpp"
#include "transport/event_log.hpp"

namespace pevsched {

struct LogBusOptions {
  bool resync = false;     // read mode: go on after damage (see LogReaderOptions)
  int max_per_handle = 1;  // read mode: log events delivered per Handle(), like lcm's file://
  bool loopback = true;    // deliver published messages to this bus's subscribers
};

class LogBus final : public Bus {
 public:
  enum class Mode { kRead, kWrite };
  LogBus(const std::string& path, Mode mode, LogBusOptions options = {});
  ~LogBus() override;

  bool good() const;
  const std::string& error() const;  // open failure, or (read) the first damage
  bool damaged() const;              // read mode: the log is truncated or corrupt
  bool at_end() const;               // read mode: no log event is left to deliver
  int64_t events_read() const;       // read mode: intact events read, matched or not
  const LogReader* reader() const { return reader_.get(); }  // read mode only, else null
  bool Close();                      // write mode: flush, fsync, close

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  // ECMAScript regex matched against the whole channel name, as LCM anchors its own.
  // Throws std::regex_error for a bad regex.
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  // Delivers pending loopback messages, then up to max_per_handle log events that match a
  // subscription (unmatched events are skipped). Never waits: a log has nothing in flight.
  // Returns the number of messages delivered; rethrows the first handler exception.
  int Handle(int timeout_ms) override;

 private:
  struct Subscription {
    std::regex regex;
    MessageHandler handler;
  };
  struct Pending {
    std::string channel;
    int64_t utime = 0;
    std::vector<uint8_t> data;
  };
  // Returns how many subscriptions matched; parks the first handler exception in *first.
  int Deliver(const ReceivedMessage& msg, std::exception_ptr* first);

  Mode mode_;
  LogBusOptions options_;
  std::unique_ptr<LogReader> reader_;
  std::unique_ptr<LogWriter> writer_;
  std::deque<Subscription> subscriptions_;  // deque: handlers may subscribe safely
  std::deque<Pending> loopback_;
};

}  // namespace pevsched
