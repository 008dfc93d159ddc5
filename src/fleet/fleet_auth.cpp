#include "fleet/fleet_auth.hpp"

#include <filesystem>

#include "config/config_error.hpp"
#include "fleet/fleet_groups.hpp"
#include "fleet/fleet_process.hpp"

namespace pevsched {

bool FleetMaySend(const FleetChannels& ch, int stations, const std::string& channel, int32_t sender) {
  const int32_t grid = stations;
  if (channel == ch.horizon || channel == ch.plan) return sender == grid;
  if (channel == ch.benchmark) return sender == kBenchmarkSender;
  if (channel == ch.problem || channel == ch.gradient || channel == ch.flux || channel == ch.allocation)
    return sender >= 0 && sender <= grid;
  return false;
}

bool FleetSigned(const FleetChannels& ch, const std::string& channel) {
  return channel == ch.horizon || channel == ch.plan || channel == ch.benchmark;
}

std::vector<int32_t> FleetAudience(const FleetChannels& ch, const Graph& graph, int32_t self,
                                   const std::string& channel) {
  const int32_t grid = graph.nodes - 1;
  std::vector<int32_t> ids;
  if (self >= 0 && self < grid && (channel == ch.gradient || channel == ch.flux)) {
    for (int peer : GroupsOf(graph, self).gradient_from) ids.push_back(peer);
    if (ids.empty() || ids.back() != grid) ids.push_back(grid);  // sorted: the grid is last
    return ids;
  }
  for (int32_t p = 0; p <= grid; ++p)  // ourselves too: only the grid holds a key with itself
    ids.push_back(p);
  return ids;
}

AuthPolicy FleetAuthPolicy(const FleetChannels& channels, const Graph& graph, int stations, int32_t self,
                           double max_clock_skew_s) {
  AuthPolicy p;
  p.self = self;
  p.authority = stations;
  p.max_clock_skew_us = static_cast<int64_t>(max_clock_skew_s * 1e6);
  p.may_send = [channels, stations](const std::string& channel, int32_t sender) {
    return FleetMaySend(channels, stations, channel, sender);
  };
  p.is_signed = [channels](const std::string& channel) { return FleetSigned(channels, channel); };
  if (graph.nodes == stations + 1) {  // computed once: every publish needs them
    const std::vector<int32_t> edges = FleetAudience(channels, graph, self, channels.gradient);
    const std::vector<int32_t> everyone = FleetAudience(channels, graph, self, channels.horizon);
    p.audience = [channels, edges, everyone](const std::string& channel) {
      return channel == channels.gradient || channel == channels.flux ? edges : everyone;
    };
  }
  return p;
}

std::optional<PartyKeys> LoadPartyKeys(const FleetProcess& fp, int32_t party, const std::string& state_dir,
                                       const std::string& key_override) {
  if (!fp.security.auth_required) return std::nullopt;
  const int32_t n = fp.horizon.stations;
  const std::string dir = !fp.security.key_dir.empty() ? fp.security.key_dir
                                                        : (std::filesystem::path(state_dir) / "keys").string();
  const std::string path = !key_override.empty() ? key_override : PartyKeyFile(dir, party, n);
  const KeyFileResult r = ReadPartyKeys(path);
  const char* key = key_override.empty() ? "security.key_dir" : "--key";
  if (r.status != KeyFileStatus::kOk) throw ConfigError(path, 0, key, r.error + " (or set security.auth: off)");
  if (r.keys.stations != n || r.keys.party != party)
    throw ConfigError(path, 0, key,
                      "expected the key file of party " + std::to_string(party) + " of a " + std::to_string(n) +
                          "-station fleet, got party " + std::to_string(r.keys.party) + " of " +
                          std::to_string(r.keys.stations) + " (pev-keygen --stations " + std::to_string(n) + " DIR)");
  return r.keys;
}

std::unique_ptr<Bus> SecureFleetBus(std::unique_ptr<Bus> bus, const FleetProcess& fp, int32_t self) {
  if (!fp.keys) return bus;
  return std::make_unique<AuthBus>(std::move(bus), *fp.keys,
                                   FleetAuthPolicy(fp.channels, fp.horizon.graph, fp.horizon.stations, self,
                                                   fp.security.max_clock_skew_s));
}

}  // namespace pevsched
