#pragma once
// Who hears what (docs/fleet.md "LCM transport"). On a udpm fleet URL with
// port P and A = n + 1 agents, agent a publishes its gradients on port P + 1 + a and its fluxes
// on port P + 1 + A + a, at the URL's address and options; every other channel stays on P. A
// station joins the gradient groups of its neighbours (the grid agent among them) and the flux
// groups of the owners of its edges, so no process receives a datagram it would discard. The
// grid agent and the recorders hear everything, so each station also sends its gradients and
// fluxes to one collector group on port P + 1 + 2A, which only they join: a process joined to
// hundreds of groups would exceed LCM's select() limit of 1024 descriptors (FD_SETSIZE).
// Recorders also join the grid agent's gradient group. Any other URL (memq://) carries the
// whole fleet on one bus.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/graph/graph.hpp"
#include "protocol/fleet_channels.hpp"
#include "transport/bus.hpp"
#include "transport/lcm_bus.hpp"
#include "transport/udpm_url.hpp"

namespace pevsched {

class FleetGroups {
 public:
  // nullopt unless `url` is udpm and every port of the layout fits below 65536.
  static std::optional<FleetGroups> For(const std::string& url, int agents);

  std::string HomeUrl() const { return base_.ToString(); }
  std::string GradientUrl(int agent) const { return base_.WithPort(base_.port + 1 + agent).ToString(); }
  std::string FluxUrl(int agent) const {
    return base_.WithPort(base_.port + 1 + agents_ + agent).ToString();
  }
  // Every station's gradients and fluxes, for the grid agent and the recorders.
  std::string CollectorUrl() const { return base_.WithPort(base_.port + 1 + 2 * agents_).ToString(); }
  int agents() const { return agents_; }

 private:
  UdpmUrl base_;
  int agents_ = 0;
};

// The per-agent groups station `self` must join: gradients of its neighbours in `graph`,
// fluxes of the owners (lower endpoints) of its edges. The grid agent (the last node) joins
// none: it hears every station on the collector group.
struct AgentGroupSet {
  std::vector<int> gradient_from, flux_from;
};
AgentGroupSet GroupsOf(const Graph& graph, int self);

// Datagrams delivered per iteration of an edge-accounting horizon (each message once to each
// process that receives it), against the minimum: every agent hears each neighbour's z once.
struct DeliveryCount {
  int64_t minimum = 0;         // 2|E|
  int64_t with_groups = 0;     // gradients to their group's joiners, fluxes to owners' peers
  int64_t without_groups = 0;  // every process hears every gradient and flux
};
// `processes`: every process on the bus besides the agents (benchmark, recorders); the
// recorders (`recorders` of them) join every group.
DeliveryCount CountDeliveries(const Graph& graph, int processes, int recorders);

// The bus for agent `self`: with groups, home = the fleet URL, plus its own routes and joins;
// without (groups off or not udpm), one LcmBus on the URL. Check good() before use.
struct AgentBus {
  std::unique_ptr<Bus> bus;
  bool good = false;
  int groups_joined = 1;
};
AgentBus OpenAgentBus(const std::string& url, bool agent_groups, const Graph& graph, int self,
                      const FleetChannels& channels, const LcmBusOptions& options = {});

// A recorder's bus: the fleet URL and, when `agents` > 0 and the URL is udpm, every agent's
// gradient and flux group.
AgentBus OpenRecorderBus(const std::string& url, int agents, const LcmBusOptions& options = {});

}  // namespace pevsched
