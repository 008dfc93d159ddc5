#include "fleet/fleet_process.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "charging/state/station_state.hpp"
#include "io/output_dir.hpp"
#include "charging/horizon/fleet_builder.hpp"
#include "charging/config/fleet_config.hpp"
#include "charging/scenario/grid_power.hpp"
#include "protocol/signal_record.hpp"
#include "charger/utc_time.hpp"
#include "fleet/ocpp_sessions.hpp"

namespace pevsched {

const char* ToString(ServiceExit code) {
  switch (code) {
    case ServiceExit::kOk: return "ok";
    case ServiceExit::kFailure: return "failure";
    case ServiceExit::kBadInput: return "bad_input";
    case ServiceExit::kNoHorizon: return "no_horizon";
    case ServiceExit::kNotCommitted: return "not_committed";
    case ServiceExit::kGridSilent: return "grid_silent";
  }
  return "?";
}

void WriteServiceStats(const std::string& dir, const std::string& name, const FleetInbox& inbox,
                       const std::string& extra_json_object) {
  if (dir.empty()) return;
  nlohmann::json j = extra_json_object.empty() ? nlohmann::json::object()
                                               : nlohmann::json::parse(extra_json_object);
  j["messages_received"] = inbox.received();
  j["messages_dropped"] = inbox.drops().ToMap(true);
  std::filesystem::create_directories(dir);
  WriteFileAtomic(std::filesystem::path(dir) / (name + ".json"), j.dump(1) + "\n");
}

}  // namespace pevsched

namespace pevsched {
namespace {

// chargers.source: ocpp replaces the scenario's sessions with the chargers' (fleet/ocpp_sessions.hpp):
// the meter, not the charger model, says what each received (the record where the meter's
// resolution cannot tell them apart: DeliveredKwh), and a charger out of control has its power
// reserved. The station state files still record the committed slots.
FleetState LoadSessionsAndState(const std::string& state_dir, int64_t k, FleetInputs* in) {
  const std::vector<StationSpec>& specs = in->config.station_specs;
  if (!in->config.chargers.ocpp) return LoadFleetState(state_dir, in->sessions, specs, k);
  OcppFleetSessions ocpp = OcppSessions(in->config, state_dir, k, charger::NowUtc());
  in->sessions = std::move(ocpp.sessions);
  FleetState state = LoadFleetState(state_dir, in->sessions, specs, k);  // delivered: the records'
  for (size_t s = 0; s < ocpp.delivered_kwh.size(); ++s)
    state.delivered_kwh[s] = DeliveredKwh(ocpp.delivered_kwh[s], state.delivered_kwh[s], ocpp.meter_tolerance_kwh[s]);
  state.reserved_kw = std::move(ocpp.reserved_kw);
  return state;
}

}  // namespace

FleetProcess LoadFleetProcess(const std::string& config_path,
                              const std::vector<std::string>& overrides, int64_t k,
                              const std::string& state_dir) {
  FleetInputs in = LoadFleetInputs(LoadFleetConfig(config_path, overrides));
  if (k < 0) k = in.config.horizon;  // the config's default horizon
  FleetState state = LoadSessionsAndState(state_dir, k, &in);
  FleetProcess fp;
  std::string error;
  if (!BuildFleetHorizon(in.config, in.data, in.sessions, state, k, &fp.horizon, &error))
    throw ConfigError(config_path, 0, "", error);
  fp.sessions = std::move(in.sessions);
  fp.station_specs = in.config.station_specs;
  fp.state = std::move(state);
  fp.config = in.config;
  fp.data = std::make_shared<const FleetData>(std::move(in.data));
  // Processes started with different overrides run different instances: make the hash say so.
  std::string joined;
  for (const std::string& o : overrides) joined += o + "\n";
  fp.horizon.config_hash ^= Fnv1a64(joined);
  const char* env = std::getenv("LCM_DEFAULT_URL");
  fp.lcm_url = !in.config.lcm.url.empty() ? in.config.lcm.url : env ? env : "";
  fp.agent_groups = in.config.lcm.agent_groups;
  fp.channels = FleetChannels(in.config.lcm.channel_prefix);
  fp.security = in.config.security;
  return fp;
}

namespace {

bool SameValue(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// Slots where the two signals differ in anything a horizon takes from them.
int DifferingSlots(const SlotSignal& a, const SlotSignal& b) {
  const size_t T = a.cap_kw.size();
  if (b.cap_kw.size() != T) return static_cast<int>(std::max(T, b.cap_kw.size()));
  int differ = 0;
  for (size_t t = 0; t < T; ++t)
    differ += a.stale != b.stale || !SameValue(a.cap_kw[t], b.cap_kw[t]) ||
              !SameValue(a.price_per_kwh[t], b.price_per_kwh[t]) || a.cap_source[t] != b.cap_source[t] ||
              a.cap_event[t] != b.cap_event[t] || a.price_event[t] != b.price_event[t];
  return differ;
}

}  // namespace

int AdoptAnnouncedSignal(const pev::horizon_t& announcement, FleetProcess* fp) {
  std::optional<SlotSignal> announced = AnnouncedSignal(announcement);
  if (!announced || !fp->data || !fp->data->grid_signal.enabled) return 0;
  const int64_t k = fp->horizon.horizon_id;
  const int differ = DifferingSlots(*announced, SignalOnSlots(fp->data->grid_signal, fp->config.clock, k,
                                                              fp->horizon.problem.slots));
  if (differ == 0) return 0;
  FleetData data = *fp->data;
  data.grid_signal.announced_from = k;
  data.grid_signal.announced = std::move(*announced);
  FleetHorizon rebuilt;
  std::string error;
  if (!BuildFleetHorizon(fp->config, data, fp->sessions, fp->state, k, &rebuilt, &error))
    throw ConfigError(fp->data->grid_signal.file, 0, "", "the grid's announced signal: " + error);
  rebuilt.config_hash = fp->horizon.config_hash;  // with the overrides' part (LoadFleetProcess)
  fp->horizon = std::move(rebuilt);  // in place: the inbox and the phases refer to it
  fp->data = std::make_shared<const FleetData>(std::move(data));
  return differ;
}

}  // namespace pevsched
