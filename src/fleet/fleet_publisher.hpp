#pragma once
// The one way a fleet process publishes (docs/fleet.md "Fleet (one horizon over LCM)"): it
// stamps every message's header (fleet, horizon, sender, iteration), numbers it on its channel
// (receivers estimate loss from the gaps in each sender's per-channel sequence numbers, and tell
// a repeat from a duplicate by it), and sends it in as many copies as asked, each with a number
// of its own. Everything goes out through the Bus interface and transport's one checked publish
// path (PublishMessage), so a Bus layer under it (AuthBus) sees every message.
#include <cstdint>
#include <map>
#include <string>

#include "pev/header_t.hpp"
#include "transport/bus.hpp"
#include "protocol/codec.hpp"

namespace pevsched {

class FleetPublisher {
 public:
  FleetPublisher(Bus& bus, int64_t fleet_id, int64_t horizon_id, int sender)
      : bus_(bus), fleet_id_(fleet_id), horizon_id_(horizon_id), sender_(sender) {}

  // Stamps m's header for `iteration` and sends `copies` copies; m keeps the last copy's header
  // (what a later Repeat sends again).
  template <class M>
  void Publish(const std::string& channel, M* m, int64_t iteration, int copies = 1) {
    m->header = Header(iteration);
    Send(channel, m, copies);
  }
  // Sends a message this publisher stamped before again, as a repeat: same iteration, new
  // sequence numbers (a receiver counts it as a repeat, not as a duplicate).
  template <class M>
  void Repeat(const std::string& channel, M m, int copies = 1) {
    Send(channel, &m, copies);
  }

  // The next sequence number `channel` would use (how many copies went out on it so far).
  int64_t Sent(const std::string& channel) const {
    const auto it = seq_.find(channel);
    return it == seq_.end() ? 0 : it->second;
  }
  int sender() const { return sender_; }

 private:
  pev::header_t Header(int64_t iteration) const {
    pev::header_t hd;
    hd.fleet_id = fleet_id_;
    hd.horizon_id = horizon_id_;
    hd.sender_id = sender_;
    hd.iteration = static_cast<int32_t>(iteration);
    hd.seq = 0;
    return hd;
  }
  template <class M>
  void Send(const std::string& channel, M* m, int copies) {
    int64_t& seq = seq_[channel];
    for (int c = 0; c < copies; ++c) {
      m->header.seq = seq++;
      PublishMessage(bus_, channel, *m);
    }
  }

  Bus& bus_;
  const int64_t fleet_id_, horizon_id_;
  const int sender_;
  std::map<std::string, int64_t> seq_;  // per channel: the next sequence number
};

}  // namespace pevsched
