#include "transport/lcm_group_bus.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>

namespace pevsched {

LcmGroupBus::LcmGroupBus(const std::string& home_url, LcmBusOptions options) : options_(options) {
  home_ = Open(home_url);
  Join(home_url);
}

LcmBus* LcmGroupBus::Open(const std::string& url) {
  auto& slot = buses_[url];
  if (!slot) {
    slot = std::make_unique<LcmBus>(url, options_);
    good_ = good_ && slot->good();
  }
  return slot.get();
}

void LcmGroupBus::Join(const std::string& url) {
  LcmBus* bus = Open(url);
  if (std::find(joined_.begin(), joined_.end(), bus) != joined_.end()) return;
  joined_.push_back(bus);
  if (!bus->good()) return;
  for (const auto& [regex, handler] : subscriptions_) bus->Subscribe(regex, handler);
}

void LcmGroupBus::Route(const std::string& channel, const std::string& url) {
  LcmBus* bus = Open(url);
  std::vector<LcmBus*>& route = routes_[channel];
  if (std::find(route.begin(), route.end(), bus) == route.end()) route.push_back(bus);
}

bool LcmGroupBus::Publish(const std::string& channel, const void* data, size_t size) {
  const auto route = routes_.find(channel);
  if (route == routes_.end()) return home_->Publish(channel, data, size);
  bool ok = true;
  for (LcmBus* bus : route->second) ok = bus->Publish(channel, data, size) && ok;
  return ok;
}

void LcmGroupBus::Subscribe(const std::string& channel_regex, MessageHandler handler) {
  for (LcmBus* bus : joined_)
    if (bus->good()) bus->Subscribe(channel_regex, handler);
  subscriptions_.emplace_back(channel_regex, std::move(handler));
}

int LcmGroupBus::Handle(int timeout_ms) {
  if (!good_) return -1;
  if (joined_.size() == 1) return joined_[0]->Handle(timeout_ms);
  std::vector<pollfd> fds;
  fds.reserve(joined_.size());
  for (LcmBus* bus : joined_) fds.push_back({bus->fileno(), POLLIN, 0});
  const int ready = ::poll(fds.data(), fds.size(), timeout_ms < 0 ? -1 : timeout_ms);
  if (ready < 0) return errno == EINTR ? 0 : -1;
  int handled = 0;
  for (size_t g = 0; g < fds.size(); ++g) {
    if (!(fds[g].revents & POLLIN)) continue;
    const int n = joined_[g]->Handle(0);
    if (n > 0) handled += n;
  }
  return handled;
}

}  // namespace pevsched
