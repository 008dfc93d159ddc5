#include "fleet/fleet_groups.hpp"

#include <algorithm>

#include "transport/lcm_group_bus.hpp"

namespace pevsched {

std::optional<FleetGroups> FleetGroups::For(const std::string& url, int agents) {
  const std::optional<UdpmUrl> base = ParseUdpmUrl(url);
  if (!base || agents <= 0 || base->port + 1 + 2 * agents > 65535) return std::nullopt;
  FleetGroups g;
  g.base_ = *base;
  g.agents_ = agents;
  return g;
}

AgentGroupSet GroupsOf(const Graph& graph, int self) {
  AgentGroupSet set;
  const int grid = graph.nodes - 1;
  if (self == grid) return set;  // the collector group brings it everything
  for (const Edge& e : graph.edges) {
    if (e.i != self && e.j != self) continue;
    set.gradient_from.push_back(e.i == self ? e.j : e.i);
    if (e.j == self) set.flux_from.push_back(e.i);  // the lower endpoint owns the edge
  }
  for (std::vector<int>* v : {&set.gradient_from, &set.flux_from}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  return set;
}

DeliveryCount CountDeliveries(const Graph& graph, int processes, int recorders) {
  const int agents = graph.nodes, grid = agents - 1;
  std::vector<int64_t> gradient_joiners(agents, 0), flux_joiners(agents, 0);
  std::vector<char> owns(agents, 0);
  for (int a = 0; a < agents; ++a) {
    const AgentGroupSet set = GroupsOf(graph, a);
    for (int from : set.gradient_from) ++gradient_joiners[from];
    for (int from : set.flux_from) ++flux_joiners[from];
  }
  for (const Edge& e : graph.edges) owns[e.i] = 1;
  DeliveryCount c;
  c.minimum = 2 * static_cast<int64_t>(graph.edges.size());
  int64_t messages = 0;
  for (int a = 0; a < agents; ++a) {
    // A station's messages reach its group's joiners and, on the collector, the grid agent and
    // the recorders; the grid's gradient reaches its group: the stations and the recorders.
    const int64_t collector = a == grid ? recorders : 1 + recorders;
    c.with_groups += gradient_joiners[a] + collector;
    ++messages;
    if (owns[a]) {
      c.with_groups += flux_joiners[a] + collector;
      ++messages;
    }
  }
  // On one group every message reaches every other process (the sender hears its own too).
  c.without_groups = messages * (agents + processes);
  return c;
}

namespace {

// The whole fleet on one LCM URL (groups off, or not udpm).
AgentBus OneBus(const std::string& url, const LcmBusOptions& options) {
  AgentBus out;
  auto bus = std::make_unique<LcmBus>(url, options);
  out.good = bus->good();
  out.bus = std::move(bus);
  return out;
}

AgentBus Opened(std::unique_ptr<LcmGroupBus> bus) {
  AgentBus out;
  out.good = bus->good();
  out.groups_joined = bus->groups_joined();
  out.bus = std::move(bus);
  return out;
}

}  // namespace

AgentBus OpenAgentBus(const std::string& url, bool agent_groups, const Graph& graph, int self,
                      const FleetChannels& channels, const LcmBusOptions& options) {
  const std::optional<FleetGroups> groups =
      agent_groups ? FleetGroups::For(url, graph.nodes) : std::nullopt;
  if (!groups) return OneBus(url, options);
  auto bus = std::make_unique<LcmGroupBus>(groups->HomeUrl(), options);
  const bool grid = self == graph.nodes - 1;
  bus->Route(channels.gradient, groups->GradientUrl(self));
  bus->Route(channels.flux, groups->FluxUrl(self));
  if (grid) {
    bus->Join(groups->CollectorUrl());
  } else {
    bus->Route(channels.gradient, groups->CollectorUrl());
    bus->Route(channels.flux, groups->CollectorUrl());
  }
  const AgentGroupSet set = GroupsOf(graph, self);
  for (int a : set.gradient_from) bus->Join(groups->GradientUrl(a));
  for (int a : set.flux_from) bus->Join(groups->FluxUrl(a));
  return Opened(std::move(bus));
}

AgentBus OpenRecorderBus(const std::string& url, int agents, const LcmBusOptions& options) {
  const std::optional<FleetGroups> groups = agents > 0 ? FleetGroups::For(url, agents) : std::nullopt;
  if (!groups) return OneBus(url, options);
  auto bus = std::make_unique<LcmGroupBus>(groups->HomeUrl(), options);
  bus->Join(groups->CollectorUrl());
  bus->Join(groups->GradientUrl(agents - 1));  // the grid agent's, which is not on the collector
  return Opened(std::move(bus));
}

}  // namespace pevsched
