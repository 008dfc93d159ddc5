// FleetConfig::IsValid and LoadFleetInputs: the checks that tie a fleet config to its data.
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "charging/config/fleet_config.hpp"
#include "charging/scenario/session_file.hpp"

namespace pevsched {

bool FleetConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (stations < 1) return fail("fleet: stations must be >= 1");
  if (slots < 1) return fail("fleet: slots must be >= 1");
  if (horizon < 0) return fail("fleet: horizon must be >= 0");
  if (clock.start().minute_of_day % kSlotMinutes != 0) return fail("fleet: start must be on a 15-min boundary");
  if (static_cast<int>(station_specs.size()) != stations) return fail("station: one spec per station is needed");
  for (const StationSpec& s : station_specs) {
    if (!(s.p_max_kw > 0) || !std::isfinite(s.p_max_kw)) return fail("station: p_max_kw must be > 0");
    if (!(s.eta > 0 && s.eta <= 1)) return fail("station: eta must be in (0, 1]");
    if (!(s.gamma > 0)) return fail("station: gamma must be > 0");
    if (!(s.energy_weight >= 0)) return fail("station: energy_weight must be >= 0");
    if (s.tariff != kDayAheadTariff && s.tariff != kGridSignalTariff && !data.tariffs.count(s.tariff))
      return fail("station: unknown tariff '" + s.tariff + "'");
  }
  if (!(station_penalty.weight > 0)) return fail("station: penalty_weight must be > 0");
  if (!(grid.quadratic > 0)) return fail("grid: quadratic must be > 0");
  if (!(grid.sigma_g >= 0)) return fail("grid: sigma_g must be >= 0");
  if (!supply.IsValid(error) || !sampling.IsValid(error)) return false;
  if (graph.nodes != stations) return fail("network: the graph must have one node per station");
  if (!graph.IsValid(error) || !schedule.IsValid(error) || !noise.IsValid(error) ||
      !dynamics.IsValid(error) || !termination.IsValid(error))
    return false;
  for (const RunSpec& r : runs)
    if (!r.dynamics.IsValid(error)) return false;
  if (!(hub_weight > 0)) return fail("network: hub_weight must be > 0");
  return true;
}

FleetInputs LoadFleetInputs(const FleetConfig& config) {
  FleetInputs in;
  in.config = config;
  in.data = LoadFleetData(config.data);
  if (config.signals == SignalSource::kOpenAdr3) {
    // The one clock reading of a horizon: staleness is judged when its inputs are loaded.
    const double now = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    in.data.grid_signal = LoadSignal(config.openadr, now);
  }
  std::string error;
  if (!CheckSamplingData(config.sampling, in.data, &error))
    throw ConfigError(config.config_file, 0, "sessions.charger_kind", error);
  if (config.supply.households > 0 && in.data.house_loads.houses.empty())
    throw ConfigError(config.data.Path(config.data.house_loads), 0, "", "expected at least one house column");
  if (config.sessions_file.empty())
    in.sessions = SampleSessions(config.sampling, in.data, config.station_specs, config.clock);
  else
    in.sessions = ReadSessionsFile(config.sessions_file, config.stations);
  return in;
}

}  // namespace pevsched
