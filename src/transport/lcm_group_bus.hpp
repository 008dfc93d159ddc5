#pragma once
// A Bus over several LCM groups: it receives from every group it joined and publishes each
// routed channel on that channel's group, everything else on its home group. A group it only
// publishes on is opened without a receive socket (LCM sets that up lazily, on the first
// subscription), so a process never hears its own per-agent traffic.
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "transport/lcm_bus.hpp"

namespace pevsched {

class LcmGroupBus final : public Bus {
 public:
  explicit LcmGroupBus(const std::string& home_url, LcmBusOptions options = {});

  // False if any group could not be opened.
  bool good() const { return good_; }
  // Receive from `url` too; every subscription, earlier or later, applies to every joined group.
  // Joining the same URL twice is a no-op.
  void Join(const std::string& url);
  // Publish `channel` (an exact name) on `url`, which need not be joined; routing a channel to
  // several URLs publishes it on each (the first route replaces the home group).
  void Route(const std::string& channel, const std::string& url);
  int groups_joined() const { return static_cast<int>(joined_.size()); }

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override;
  // Waits up to timeout_ms (< 0: forever) for any joined group, then drains every ready one.
  int Handle(int timeout_ms) override;

 private:
  LcmBus* Open(const std::string& url);

  LcmBusOptions options_;
  bool good_ = true;
  std::map<std::string, std::unique_ptr<LcmBus>> buses_;  // by URL
  std::vector<LcmBus*> joined_;
  std::map<std::string, std::vector<LcmBus*>> routes_;  // channel -> buses
  LcmBus* home_ = nullptr;
  std::vector<std::pair<std::string, MessageHandler>> subscriptions_;
};

}  // namespace pevsched
