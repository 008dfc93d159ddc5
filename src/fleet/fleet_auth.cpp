#include "fleet/fleet_auth.hpp"

#include <filesystem>

#include "config/config_error.hpp"
#include "fleet/fleet_process.hpp"
#include "transport/fleet_key.hpp"

namespace pevsched {

bool FleetMaySend(const FleetChannels& ch, int stations, const std::string& channel, int32_t sender) {
  const int32_t grid = stations;
  if (channel == ch.horizon || channel == ch.plan) return sender == grid;
  if (channel == ch.benchmark) return sender == kBenchmarkSender;
  if (channel == ch.problem || channel == ch.gradient || channel == ch.flux || channel == ch.allocation)
    return sender >= 0 && sender <= grid;
  return false;
}

AuthPolicy FleetAuthPolicy(const FleetChannels& channels, int stations, int32_t self, double max_clock_skew_s) {
  AuthPolicy p;
  p.self = self;
  p.authority = stations;
  p.max_clock_skew_us = static_cast<int64_t>(max_clock_skew_s * 1e6);
  p.may_send = [channels, stations](const std::string& channel, int32_t sender) {
    return FleetMaySend(channels, stations, channel, sender);
  };
  return p;
}

std::optional<FleetSecret> LoadFleetSecret(const FleetProcess& fp, const std::string& state_dir,
                                           const std::string& key_override) {
  if (!fp.security.auth_required) return std::nullopt;
  const std::string path = !key_override.empty()         ? key_override
                           : !fp.security.key_file.empty() ? fp.security.key_file
                                                           : (std::filesystem::path(state_dir) / "fleet.key").string();
  const KeyFileResult key = ReadFleetSecret(path);
  if (key.status != KeyFileStatus::kOk)
    throw ConfigError(path, 0, "security.key_file", key.error + " (or set security.auth: off)");
  return key.secret;
}

std::unique_ptr<Bus> SecureFleetBus(std::unique_ptr<Bus> bus, const FleetProcess& fp, int32_t self) {
  if (!fp.secret) return bus;
  return std::make_unique<AuthBus>(std::move(bus), *fp.secret,
                                   FleetAuthPolicy(fp.channels, fp.horizon.stations, self,
                                                   fp.security.max_clock_skew_s));
}

}  // namespace pevsched
