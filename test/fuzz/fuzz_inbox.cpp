// FleetInbox's accept path, the fleet's one receive screen: arbitrary bytes on each of its
// channels (the input's first byte picks the channel, the rest is the message) reach the
// handlers exactly as the bus delivers them. Nothing may crash, and what it keeps must have
// the horizon's shape: a gradient or flux unpacked to T slots.
#include <functional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "fleet/fleet_inbox.hpp"
#include "fuzz_util.hpp"

namespace {

using namespace pevsched;
using pevsched::fuzz::DirectBus;

// The fleet of transport/messages.hpp: fleet 7, horizon 42, stations 0..4, grid 5, T = 3.
AllocationInstance MakeInstance() {
  AllocationInstance in;
  const int agents = 6, T = 3;
  in.problem.slots = T;
  in.problem.a = Eigen::VectorXd::Ones(agents);
  in.problem.b = Eigen::VectorXd::Constant(T, 10.0);
  in.problem.costs.resize(agents);
  in.problem.active.assign(static_cast<size_t>(agents) * T, 1);
  in.problem.active[1] = 0;  // station 0 is absent in slot 1: lean messages carry 2 values
  in.x0 = AgentMatrix::Zero(agents, T);
  return in;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const AllocationInstance instance = MakeInstance();
  static const FleetChannels channels;
  if (size < 1) return 0;
  const std::string names[] = {channels.horizon, channels.problem,    channels.gradient, channels.flux,
                               channels.allocation, channels.plan, channels.benchmark};
  DirectBus bus;
  InboxIdentity id;
  id.fleet_id = 7;
  id.horizon_id = 42;
  id.self = 5;
  id.agents = 6;
  id.slots = 3;
  id.instance = &instance;
  FleetInbox inbox(bus, channels, id, NegotiationOptions{});
  // The rest of the input is the message, delivered twice (the duplicate path too).
  const std::string& channel = names[data[0] % 7];
  bus.Deliver(channel, data + 1, size - 1);
  bus.Deliver(channel, data + 1, size - 1);
  for (int s = 0; s < id.agents; ++s) {
    if (const pev::gradient_t* g = inbox.LastGradient(s))
      fuzz::Check(g->x.size() == 3u && g->z.size() == 3u, "kept gradients are unpacked to T");
    if (const pev::flux_t* f = inbox.LatestFlux(s))
      for (const auto& row : f->cumulative) fuzz::Check(row.size() == 3u, "kept fluxes are unpacked to T");
  }
  return 0;
}
