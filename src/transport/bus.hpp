#pragma once
// The one small interface services use to talk (Drake-style): a real LCM implementation and a
// log-backed one for tests and offline tools. Handlers run inside Handle(); an exception thrown
// by a handler is caught at the C callback boundary and rethrown from Handle().
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "transport/drop_reason.hpp"

namespace pevsched {

struct ReceivedMessage {
  std::string channel;
  int64_t receive_utime = 0;  // microseconds, as LCM stamps it
  const void* data = nullptr;
  size_t size = 0;
};
using MessageHandler = std::function<void(const ReceivedMessage&)>;

class Bus {
 public:
  virtual ~Bus() = default;
  virtual bool Publish(const std::string& channel, const void* data, size_t size) = 0;
  // channel is a regular expression, as in LCM.
  virtual void Subscribe(const std::string& channel_regex, MessageHandler handler) = 0;
  // Dispatches pending messages; waits at most timeout_ms for the first. Returns the number of
  // messages handled (0 on timeout). Rethrows a handler's exception.
  virtual int Handle(int timeout_ms) = 0;
  // Messages this bus itself refused before any handler saw them (AuthBus: bad_mac, replayed,
  // ...), by reason; a plain transport refuses none.
  virtual DropCounters TransportDrops() const { return {}; }
};

}  // namespace pevsched
