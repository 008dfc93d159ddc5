#pragma once
// Bus over a live LCM instance (udpm:// for the fleet, memq:// for unit tests).
//
// URLs: empty means $LCM_DEFAULT_URL, else LCM's default (udpm://239.255.76.67:7667?ttl=0).
// Debian's LCM 1.3.1 understands udpm options ttl and recv_buf_size; give the fleet a large
// kernel receive buffer, e.g. udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304 (the kernel
// caps it at net.core.rmem_max). Without a multicast route (`ip route add 224.0.0.0/4 dev lo`)
// udpm fails to publish.
//
// Threads: Publish() may be called from any thread (LCM locks it); Subscribe() and Handle()
// belong to one thread, and handlers run on it, inside Handle(). A ReceivedMessage's bytes are
// valid only during the handler call.
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "transport/bus.hpp"

namespace lcm {
class LCM;
}

namespace pevsched {
namespace detail {
struct LcmSubscription;
}

struct LcmBusOptions {
  // LCM 1.3.1 queues 30 messages per subscription by default and silently drops the rest.
  int queue_capacity = 10000;
  // Handle() stops draining after this many messages, so a flood cannot starve the caller.
  int max_per_handle = 100000;
};

class LcmBus final : public Bus {
 public:
  explicit LcmBus(const std::string& url = "", LcmBusOptions options = {});
  ~LcmBus() override;
  LcmBus(const LcmBus&) = delete;
  LcmBus& operator=(const LcmBus&) = delete;

  // False if LCM could not be created (bad URL, unknown provider, no multicast route).
  bool good() const;
  // The URL asked for, after applying $LCM_DEFAULT_URL (empty: LCM's built-in default).
  const std::string& url() const { return url_; }

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  // Throws std::invalid_argument if LCM rejects the regex (a programming or CLI error: the Bus
  // interface has no status return here).
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  // Waits up to timeout_ms (< 0: forever) for one message, then drains whatever else is
  // pending. Returns the number of messages dispatched, 0 on timeout, -1 on a transport error
  // (also when the bus is not good()). Rethrows the first exception a handler threw, after the
  // LCM call has returned; the bus stays usable.
  int Handle(int timeout_ms) override;
  // For poll()/select() loops; -1 if not good().
  int fileno() const;

 private:
  std::string url_;
  LcmBusOptions options_;
  std::vector<std::unique_ptr<detail::LcmSubscription>> subscriptions_;
  std::exception_ptr pending_;
  std::unique_ptr<lcm::LCM> lcm_;  // last member: destroyed first, before what it points to
};

}  // namespace pevsched
