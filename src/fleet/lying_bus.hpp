#pragma once
// A test-only lie (docs/security.md "What an insider can do"): a station that speaks as itself,
// with valid tags, but scales what it tells its neighbours of its own edges, its gradients'
// z and its fluxes, by `factor`. It sits between the session and the AuthBus, so the station
// computes honestly and only its words lie: the insider the issue asks the fleet to survive
// (pev-station --test-lie FACTOR). Nothing else is touched; other channels pass as they are.
#include <string>

#include "protocol/fleet_channels.hpp"
#include "transport/bus.hpp"

namespace pevsched {

class LyingBus final : public Bus {
 public:
  LyingBus(Bus& inner, const FleetChannels& channels, double factor) : inner_(inner), channels_(channels), factor_(factor) {}

  bool Publish(const std::string& channel, const void* data, size_t size) override;
  void Subscribe(const std::string& channel_regex, MessageHandler handler) override {
    inner_.Subscribe(channel_regex, std::move(handler));
  }
  int Handle(int timeout_ms) override { return inner_.Handle(timeout_ms); }
  DropCounters TransportDrops() const override { return inner_.TransportDrops(); }
  int64_t lies() const { return lies_; }

 private:
  Bus& inner_;
  FleetChannels channels_;
  double factor_;
  int64_t lies_ = 0;
};

}  // namespace pevsched
