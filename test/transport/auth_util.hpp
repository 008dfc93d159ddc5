#pragma once
// What the AuthBus tests share (src/transport/auth_bus.hpp): a dealt 5-station fleet (the grid
// is party 5), the fleet's rules in small, sealing as any sender with whatever keys one holds,
// and a listener that keeps every payload it is given. Over an InProcessHub: every test is a
// real publish and a real receive.
#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "messages.hpp"
#include "transport/auth_bus.hpp"
#include "protocol/codec.hpp"
#include "transport/fleet_key.hpp"
#include "transport/in_process_bus.hpp"

namespace pevsched::auth_test {

constexpr int32_t kGrid = 5;  // the authority, as the grid agent n of a 5-station fleet
inline const std::string kGradient = "PEV_GRADIENT", kPlan = "PEV_PLAN", kHorizonChannel = "PEV_HORIZON";

// The fleet every test speaks in, and another fleet's keys (an outsider's).
inline const std::vector<PartyKeys>& Fleet() {
  static const std::vector<PartyKeys> keys = DealFleetKeys(kGrid, 1);
  return keys;
}
inline const std::vector<PartyKeys>& OtherFleet() {
  static const std::vector<PartyKeys> keys = DealFleetKeys(kGrid, 1);
  return keys;
}

// Stations and the grid may send gradients; only the grid sends plans and horizons, signed.
inline AuthPolicy Policy(int32_t self, std::atomic<int64_t>* clock = nullptr) {
  AuthPolicy p;
  p.self = self;
  p.authority = kGrid;
  p.may_send = [](const std::string& channel, int32_t sender) {
    if (channel == kGradient) return sender >= 0 && sender <= kGrid;
    return sender == kGrid;
  };
  p.is_signed = [](const std::string& channel) { return channel != kGradient; };
  if (clock) p.clock_us = [clock] { return clock->load(); };
  return p;
}

// `body` sealed as f.sender by whoever holds `as`: signed if `as` is a grid's file and the
// channel is signed, else tagged for every party `as` shares a key with.
inline std::vector<uint8_t> SealWith(const std::string& channel, const std::vector<uint8_t>& body, TrailerFields f,
                                     const PartyKeys& as, const std::vector<int32_t>& revoked = {}) {
  if (f.epoch == 0) f.epoch = as.epoch;
  if (channel != kGradient && as.grid_secret)
    return SealSigned(channel, body.data(), body.size(), f, revoked, *as.grid_secret);
  std::vector<std::pair<int32_t, const PairKey*>> to;
  for (int32_t p = 0; p <= as.stations; ++p)
    if (const PairKey* k = as.With(p)) to.emplace_back(p, k);
  return SealMacs(channel, body.data(), body.size(), f, to);
}

inline std::vector<uint8_t> Bytes(const pev::gradient_t& g) { return Encode(g); }

// Every datagram `bus` hears, as an eavesdropper would keep it (trailer and all).
inline void Capture(Bus& bus, std::vector<std::vector<uint8_t>>* out) {
  bus.Subscribe(".*", [out](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    out->emplace_back(p, p + m.size);
  });
}

// A receiver that keeps every payload its handlers are given.
struct Listener {
  std::unique_ptr<InProcessBus> raw;
  std::unique_ptr<AuthBus> bus;
  std::vector<std::vector<uint8_t>> got;

  Listener(InProcessHub& hub, const PartyKeys& keys, AuthPolicy policy) : raw(hub.Connect()) {
    bus = std::make_unique<AuthBus>(*raw, keys, std::move(policy));
    for (const std::string& ch : {kGradient, kPlan, kHorizonChannel})
      bus->Subscribe("^" + ch + "$", [this](const ReceivedMessage& m) {
        const auto* p = static_cast<const uint8_t*>(m.data);
        got.emplace_back(p, p + m.size);
      });
  }
  void Drain() {
    while (bus->Handle(0) > 0) {
    }
  }
  int64_t Drops(DropReason r) const { return bus->TransportDrops().Get(r); }
};

}  // namespace pevsched::auth_test
