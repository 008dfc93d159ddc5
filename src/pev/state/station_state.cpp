#include "pev/state/station_state.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/config_error.hpp"
#include "io/output_dir.hpp"
#include "pev/state/charging.hpp"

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

StationState LoadStationState(const std::string& dir, int station) {
  const std::string path = StationStatePath(dir, station);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    StationState state;
    state.station = station;
    return state;
  }
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  return ParseStationState(text, path, station);
}

StationState ParseStationState(const std::string& text, const std::string& path, int station) {
  StationState state;
  state.station = station;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (j.at("station").get<int>() != station)
      throw ConfigError(path, 0, "station", fmt::format("expected station {}", station));
    for (const auto& [k, c] : j.at("committed").items())
      state.committed[std::stoll(k)] = {c.at("session").get<int>(), c.at("power_kw").get<double>(),
                                        c.at("energy_kwh").get<double>(), c.value("source", "plan")};
    if (j.contains("plans"))
      for (const auto& [k, x] : j["plans"].items()) state.plans[std::stoll(k)] = x.get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path, 0, "", std::string("corrupt station state: ") + e.what());
  } catch (const std::logic_error& e) {  // std::stoll on a horizon key that is not a number
    throw ConfigError(path, 0, "committed", std::string("horizon keys must be integers: ") + e.what());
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

FleetState LoadFleetState(const std::string& dir, int stations, size_t sessions, int64_t k) {
  FleetState state;
  state.next_slot = k;
  state.delivered_kwh.assign(sessions, 0.0);
  for (int i = 0; i < stations; ++i) {
    const StationState s = LoadStationState(dir, i);
    state.plan_before.push_back(s.PlanBefore(k));
    for (const auto& [slot, c] : s.committed)
      if (slot < k && c.session >= 0 && static_cast<size_t>(c.session) < sessions) state.delivered_kwh[c.session] += c.energy_kwh;
  }
  return state;
}

void SaveStationState(const std::string& dir, const StationState& state) {
  nlohmann::json committed = nlohmann::json::object();
  for (const auto& [k, c] : state.committed)
    committed[std::to_string(k)] = {{"session", c.session}, {"power_kw", c.power_kw},
                                    {"energy_kwh", c.energy_kwh}, {"source", c.source}};
  nlohmann::json j = {{"station", state.station}, {"committed", committed}};
  nlohmann::json plans = nlohmann::json::object();
  for (const auto& [k, x] : state.plans) plans[std::to_string(k)] = x;
  j["plans"] = plans;
  std::filesystem::create_directories(dir);
  WriteFileAtomic(StationStatePath(dir, state.station), j.dump(1) + "\n");
}

}  // namespace pevsched
