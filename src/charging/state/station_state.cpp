#include "charging/state/station_state.hpp"

#include <charconv>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/json_file.hpp"
#include "config/limits.hpp"
#include "io/output_dir.hpp"
#include "charging/model/scenario_clock.hpp"
#include "charging/state/charging.hpp"

namespace pevsched {

PlanRow StationState::PlanBefore(int64_t k) const {
  auto it = plans.lower_bound(k);
  if (it == plans.begin()) return {};
  --it;
  return {it->first, it->second};
}

void StationState::CommitPlan(int64_t k, std::vector<double> x_kw) {
  plans[k] = std::move(x_kw);
  const PlanRow before = PlanBefore(k);
  for (auto it = plans.begin(); it != plans.end();)
    it = (it->first != k && it->first != before.horizon) ? plans.erase(it) : std::next(it);
}

std::string StationStatePath(const std::string& dir, int station) {
  return (std::filesystem::path(dir) / fmt::format("station_{}.json", station)).string();
}

StationState LoadStationState(const std::string& dir, int station, const std::vector<Session>& sessions,
                              const StationSpec& spec) {
  const std::string path = StationStatePath(dir, station);
  if (!std::filesystem::exists(path)) {
    StationState state;
    state.station = station;
    return state;
  }
  return ParseStationState(JsonFile::Read(path), station, sessions, spec);
}

StationState ParseStationState(const JsonFile& f, int station, const std::vector<Session>& sessions,
                               const StationSpec& spec) {
  StationState state;
  state.station = station;
  f.Object({}, {"station", "committed", "plans"});
  if (f.Integer({"station"}, 0, limits::kMaxStations - 1) != station)
    f.Fail({"station"}, fmt::format("expected {}, the station this file is named after", station));
  auto slot_key = [&](const std::string& section, const std::string& key) {
    int64_t k = -1;
    const auto [end, ec] = std::from_chars(key.data(), key.data() + key.size(), k);
    if (key.empty() || ec != std::errc() || end != key.data() + key.size() || k < 0 || k > limits::kMaxAbsoluteSlot)
      f.Fail({section, key}, fmt::format("expected a slot key, an integer in [0, {}]", limits::kMaxAbsoluteSlot));
    return k;
  };
  std::map<int, double> delivered;  // by session, over every committed slot
  for (const auto& [key, value] : f.Object({"committed"}, {}).items()) {
    const int64_t k = slot_key("committed", key);
    f.Object({"committed", key}, {"session", "power_kw", "energy_kwh", "source"});
    const int plugged = SessionPluggedAt(sessions, station, k);
    const int session = static_cast<int>(f.Integer({"committed", key, "session"}, -1, static_cast<int64_t>(sessions.size()) - 1));
    if (session != plugged)
      f.Fail({"committed", key, "session"},
             fmt::format("expected {}, the session the scenario has plugged in at station {} in slot {} (-1: none)",
                         plugged, station, k));
    const double limit = session >= 0 ? SessionPowerLimitKw(sessions[session], spec) : 0.0;
    const double power = f.Number({"committed", key, "power_kw"}, 0.0, limit,
                                  "kW (min(charger, EV AC limit); 0 while nothing is plugged in)");
    // ApplyCharge stores exactly eta * slot_h * power; the 1e-9 slack admits a file whose
    // energies were rounded (hand-written, or a tool that printed fewer digits).
    const double stored = spec.eta * kSlotHours * power;
    const double energy = f.Number({"committed", key, "energy_kwh"}, 0.0, limits::kMaxBatteryKwh, "kWh");
    if (energy > stored * (1 + 1e-9))
      f.Fail({"committed", key, "energy_kwh"},
             fmt::format("expected at most eta * slot hours * power_kw = {} kWh, got {}", stored, energy));
    const std::string source = value.contains("source") ? f.String({"committed", key, "source"}) : "plan";
    if (source != "plan" && source != "fallback") f.Fail({"committed", key, "source"}, "expected plan or fallback");
    if (session >= 0 && (delivered[session] += energy) > sessions[session].energy_kwh + 1e-9)
      f.Fail({"committed", key, "energy_kwh"},
             fmt::format("expected session {} to receive at most the {} kWh it asked for (battery {} kWh), got {} kWh "
                         "by slot {}", session, sessions[session].energy_kwh, sessions[session].battery_kwh,
                         delivered[session], k));
    state.committed[k] = {session, power, energy, source};
  }
  if (f.root().contains("plans"))
    for (const auto& [key, row] : f.Object({"plans"}, {}).items()) {
      const int64_t k = slot_key("plans", key);
      if (!row.is_array() || row.empty() || row.size() > static_cast<size_t>(limits::kMaxHorizonSlots))
        f.Fail({"plans", key}, fmt::format("expected a list of 1 to {} powers (kW)", limits::kMaxHorizonSlots));
      std::vector<double>& x = state.plans[k];
      for (size_t t = 0; t < row.size(); ++t)
        x.push_back(f.Number({"plans", key, std::to_string(t)}, 0.0, spec.p_max_kw, "kW (station.p_max_kw)"));
    }
  return state;
}

CommittedSlot ApplyHorizonSlot(const std::vector<Session>& sessions, const StationSpec& spec, int64_t k,
                               int session, const std::vector<double>* committed_row,
                               double delivered_kwh, StationState* state) {
  const double planned = committed_row ? (committed_row->empty() ? 0.0 : (*committed_row)[0])
                                       : state->PlanBefore(k).PowerAt(k);
  const AppliedCharge applied =
      ApplyCharge(session >= 0 ? &sessions[session] : nullptr, spec, k, planned, session >= 0 ? delivered_kwh : 0.0);
  const CommittedSlot slot{session, applied.power_kw, applied.energy_kwh, committed_row ? "plan" : "fallback"};
  state->committed[k] = slot;
  if (committed_row) state->CommitPlan(k, *committed_row);
  return slot;
}

FleetState FleetStateOf(const std::vector<StationState>& stations, const std::vector<Session>& sessions, int64_t k) {
  FleetState state;
  state.next_slot = k;
  state.delivered_kwh.assign(sessions.size(), 0.0);
  for (const StationState& s : stations) {
    state.plan_before.push_back(s.PlanBefore(k));
    for (const auto& [slot, c] : s.committed)
      if (slot < k && c.session >= 0) state.delivered_kwh[c.session] += c.energy_kwh;
  }
  return state;
}

std::vector<StationState> LoadStationStates(const std::string& dir, const std::vector<Session>& sessions,
                                            const std::vector<StationSpec>& specs) {
  std::vector<StationState> stations;
  for (size_t i = 0; i < specs.size(); ++i) stations.push_back(LoadStationState(dir, static_cast<int>(i), sessions, specs[i]));
  return stations;
}

FleetState LoadFleetState(const std::string& dir, const std::vector<Session>& sessions,
                          const std::vector<StationSpec>& specs, int64_t k) {
  return FleetStateOf(LoadStationStates(dir, sessions, specs), sessions, k);
}

namespace {

std::string StationStateText(const StationState& state) {
  nlohmann::json committed = nlohmann::json::object();
  for (const auto& [k, c] : state.committed)
    committed[std::to_string(k)] = {{"session", c.session}, {"power_kw", c.power_kw},
                                    {"energy_kwh", c.energy_kwh}, {"source", c.source}};
  nlohmann::json j = {{"station", state.station}, {"committed", committed}};
  nlohmann::json plans = nlohmann::json::object();
  for (const auto& [k, x] : state.plans) plans[std::to_string(k)] = x;
  j["plans"] = plans;
  return j.dump(1) + "\n";
}

}  // namespace

void SaveStationState(const std::string& dir, const StationState& state) { SaveStationStates(dir, {state}); }

void SaveStationStates(const std::string& dir, const std::vector<StationState>& states) {
  std::filesystem::create_directories(dir);
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  for (const StationState& state : states) files.emplace_back(StationStatePath(dir, state.station), StationStateText(state));
  WriteFilesAtomic(files);
}

}  // namespace pevsched
